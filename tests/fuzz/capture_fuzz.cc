// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: a capture folder (mapping's Capture::Open and LoadView):
// rgb.txt, depth.txt, groundtruth.txt, odometry.txt, camera.json,
// camera.yaml, the PNG frames they name and .pcd files. One input is a small
// archive of such files,
//   === NAME\n<bytes up to the next "\n=== " line or the end>
// written into a scratch folder (NAME: letters, digits, '_', '-', '.', '/';
// no "..", at most 12 files). The folder must open and its first frames
// load, or give an error that names the folder (or the absolute path a
// list gave); never a crash.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "somkb/mapping/capture.h"

namespace fs = std::filesystem;

namespace {

const fs::path& ScratchDir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("somkb-fuzz-capture-" + std::to_string(getpid()));
  return dir;
}

bool SafeName(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '/' ||
      name.find("..") != std::string_view::npos)
    return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '/';
    if (!ok) return false;
  }
  return true;
}

// Writes the archive's files under dir; false when no file was written.
bool Unpack(std::string_view all, const fs::path& dir) {
  constexpr std::string_view kMark = "=== ";
  if (all.substr(0, kMark.size()) != kMark) return false;
  int files = 0;
  while (!all.empty() && files < 12) {
    all.remove_prefix(kMark.size());
    const size_t eol = all.find('\n');
    const std::string_view name = all.substr(0, eol);
    all = eol == std::string_view::npos ? std::string_view() : all.substr(eol + 1);
    const size_t next = all.find("\n=== ");
    const std::string_view body = all.substr(0, next);
    all = next == std::string_view::npos ? std::string_view() : all.substr(next + 1);
    if (!SafeName(name)) continue;
    std::error_code ec;
    const fs::path file = dir / std::string(name);
    fs::create_directories(file.parent_path(), ec);
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) continue;
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    ++files;
  }
  return files > 0;
}

// The error names the folder, or the absolute path a list gave for a frame
// (rgb.txt may name files anywhere).
void MustNameTheFolder(const somkb::Status& st) {
  if (st.message().find(ScratchDir().string()) != std::string::npos) return;
  if (!st.message().empty() && st.message()[0] == '/') return;
  std::fprintf(stderr, "capture: error without the file or folder: %s\n", st.ToString().c_str());
  __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path& dir = ScratchDir();
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (!Unpack(std::string_view(reinterpret_cast<const char*>(data), size), dir)) return 0;
  somkb::mapping::CaptureOptions options;
  options.max_frames = 3;
  auto cap = somkb::mapping::Capture::Open(dir.string(), options);
  const bool verbose = std::getenv("SOMKB_FUZZ_VERBOSE") != nullptr;  // to check the seeds
  if (verbose)
    std::fprintf(stderr, "capture: %s\n", cap.ok() ? "opened" : cap.status().ToString().c_str());
  if (!cap.ok()) {
    MustNameTheFolder(cap.status());
    return 0;
  }
  for (size_t i = 0; i < cap->size(); ++i) {
    auto view = cap->LoadView(i);
    if (verbose)
      std::fprintf(stderr, "capture: view %zu: %s\n", i,
                   view.ok() ? "ok" : view.status().ToString().c_str());
    if (!view.ok()) {
      MustNameTheFolder(view.status());
      continue;
    }
    float sum = 0;
    for (const auto& p : view->points)
      if (std::isfinite(p.z())) sum += p.z();
    if (!view->colors.empty() && view->colors.size() != view->points.size()) __builtin_trap();
    (void)sum;
  }
  return 0;
}
