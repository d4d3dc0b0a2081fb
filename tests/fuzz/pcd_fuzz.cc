// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: the PCD reader (mapping's LoadPcdView over PCL's
// PCDReader: ascii, binary, binary_compressed headers and data). The input is
// one .pcd file; it must load into a view or give an error, never crash.
// PCL reads from a path, so each input is written to one scratch file.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "somkb/mapping/capture.h"

namespace {

const std::string& ScratchFile() {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("somkb-fuzz-pcd-" + std::to_string(getpid()) + ".pcd"))
                                      .string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = ScratchFile();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto view = somkb::mapping::LoadPcdView(path);
  // SOMKB_FUZZ_VERBOSE=1: say what each input gave (to check the seeds load).
  if (std::getenv("SOMKB_FUZZ_VERBOSE") != nullptr)
    std::fprintf(stderr, "pcd: %s\n",
                 view.ok() ? ("ok, " + std::to_string(view->points.size()) + " points").c_str()
                           : view.status().ToString().c_str());
  if (view.ok()) {
    // Touch what a caller reads: every point and colour, the organised shape.
    float sum = 0;
    for (const auto& p : view->points)
      if (std::isfinite(p.x())) sum += p.x();
    for (const auto& c : view->colors) sum += c[0];
    if (view->organised() && !view->gray.empty() && view->gray.size() != view->points.size())
      __builtin_trap();
    if (!view->colors.empty() && view->colors.size() != view->points.size()) __builtin_trap();
    (void)sum;
  } else if (view.status().message().find(path) == std::string::npos) {
    // Every error names the file it is about.
    std::fprintf(stderr, "pcd: error without the file name: %s\n",
                 view.status().ToString().c_str());
    __builtin_trap();
  }
  return 0;
}
