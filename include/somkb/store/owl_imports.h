// SPDX-License-Identifier: BSD-3-Clause
//
// Where an owl:imports target is found on disk, as KnowRob's owl_parse/1
// finds it through ROS: package://PKG/path in a search path of package
// folders (ROS_PACKAGE_PATH-style), a relative IRI next to the importing
// file, file:// URLs, and an http(s) ontology IRI by its file name in the
// search path. Nothing is fetched from the network.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace somkb::store {

// The folders searched for imports, in order. A folder is either one that
// holds packages (DIR/PKG/...) or a package itself (its name is PKG).
struct OwlPath {
  std::vector<std::filesystem::path> dirs;

  // `colon_list` split at ':' (empty entries dropped), e.g. an --owl-path
  // value or the SOMKB_OWL_PATH / ROS_PACKAGE_PATH variables.
  void Append(std::string_view colon_list);
  // SOMKB_OWL_PATH, then ROS_PACKAGE_PATH, from the environment.
  static OwlPath FromEnvironment();
};

// The file `iri` names, imported by `importing_file`; nullopt when none of
// the places above has it.
std::optional<std::filesystem::path> ResolveImport(std::string_view iri,
                                                   const std::filesystem::path& importing_file,
                                                   const OwlPath& path);

}  // namespace somkb::store
