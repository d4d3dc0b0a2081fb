// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/owl_imports.h"

#include <cstdlib>
#include <system_error>

namespace somkb::store {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> IfFile(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p : c;
}

bool HasScheme(std::string_view iri) {
  std::size_t colon = iri.find(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  for (std::size_t i = 0; i < colon; ++i) {
    char c = iri[i];
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
              (i > 0 && ((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.'));
    if (!ok) return false;
  }
  return true;
}

// An IRI's path without query and fragment.
std::string_view StripFragment(std::string_view s) {
  std::size_t cut = s.find_first_of("#?");
  return cut == std::string_view::npos ? s : s.substr(0, cut);
}

}  // namespace

void OwlPath::Append(std::string_view colon_list) {
  while (!colon_list.empty()) {
    std::size_t colon = colon_list.find(':');
    std::string_view one = colon_list.substr(0, colon);
    if (!one.empty()) dirs.emplace_back(std::string(one));
    if (colon == std::string_view::npos) break;
    colon_list.remove_prefix(colon + 1);
  }
}

OwlPath OwlPath::FromEnvironment() {
  OwlPath p;
  if (const char* v = std::getenv("SOMKB_OWL_PATH")) p.Append(v);
  if (const char* v = std::getenv("ROS_PACKAGE_PATH")) p.Append(v);
  return p;
}

std::optional<fs::path> ResolveImport(std::string_view iri,
                                      const fs::path& importing_file,
                                      const OwlPath& path) {
  iri = StripFragment(iri);
  if (iri.empty()) return std::nullopt;
  const fs::path here = importing_file.parent_path();
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (iri.substr(0, kPackage.size()) == kPackage) {
    std::string_view rest = iri.substr(kPackage.size());
    std::size_t slash = rest.find('/');
    if (slash == std::string_view::npos || slash == 0) return std::nullopt;
    const std::string pkg(rest.substr(0, slash));
    const fs::path inside(std::string(rest.substr(slash + 1)));
    for (const fs::path& d : path.dirs) {
      if (auto f = IfFile(d / pkg / inside)) return f;
      if (d.filename() == pkg || (d.filename().empty() && d.parent_path().filename() == pkg)) {
        if (auto f = IfFile(d / inside)) return f;
      }
    }
    return std::nullopt;
  }
  if (iri.substr(0, kFile.size()) == kFile) return IfFile(fs::path(std::string(iri.substr(7))));
  if (!HasScheme(iri)) return IfFile(here / std::string(iri));
  // An ontology IRI (http://knowrob.org/kb/knowrob.owl): its file name, next
  // to the importing file or in a search folder (or its owl/ folder).
  std::string_view name = iri.substr(iri.rfind('/') + 1);
  if (name.empty()) return std::nullopt;
  if (auto f = IfFile(here / std::string(name))) return f;
  for (const fs::path& d : path.dirs) {
    if (auto f = IfFile(d / std::string(name))) return f;
    if (auto f = IfFile(d / "owl" / std::string(name))) return f;
  }
  return std::nullopt;
}

}  // namespace somkb::store
