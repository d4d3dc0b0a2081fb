// SPDX-License-Identifier: BSD-3-Clause
//
// Runs the real `somkb` binary from tests (tests/cli, tests/server) and
// captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace somkb::cli_testing {

// What one run of the binary gave.
struct Outcome {
  int code = -1;  // exit status; -1 when killed by a signal
  std::string out;
  std::string err;
};

// The whole file as bytes ("" when it cannot be read).
inline std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Single-quotes `s` for /bin/sh.
inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

// Runs `exe ARGS...` with the working directory `dir`; stdout and stderr go
// to dir/out.txt and dir/err.txt, read back into the Outcome.
inline Outcome RunSomkb(const std::string& exe,
                        const std::vector<std::string>& args,
                        const std::filesystem::path& dir) {
  std::string cmd = "cd " + ShellQuote(dir.string()) + " && " + ShellQuote(exe);
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " >out.txt 2>err.txt";
  const int status = std::system(cmd.c_str());
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(dir / "out.txt");
  r.err = ReadFile(dir / "err.txt");
  return r;
}

}  // namespace somkb::cli_testing
