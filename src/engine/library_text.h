// SPDX-License-Identifier: BSD-3-Clause
//
// The Prolog library text compiled into the binary (see CMakeLists.txt).
#pragma once

#include <string_view>
#include <vector>

namespace somkb::engine::internal {

struct LibraryText {
  std::string_view file;  // "library/lists.pl", for diagnostics
  std::string_view text;
};

// The bundled .pl files in the order library.cmake lists them.
const std::vector<LibraryText>& LibraryTexts();

}  // namespace somkb::engine::internal
