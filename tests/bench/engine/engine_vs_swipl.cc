// SPDX-License-Identifier: BSD-3-Clause
//
// somkb_bench_engine: runs the same Prolog benchmark programs
// (tests/bench/engine/programs/*.pl) in the somkb engine and in `swipl`
// (Debian's swi-prolog-core) in one run, and prints medians, the speed ratio
// against swipl (swipl time / somkb time: above 1 means faster than swipl),
// LIPS for naive reverse and memory per clause for the fact table.
// Figures are printed, never asserted; --smoke runs tiny sizes (the ctest).
//
//   somkb_bench_engine [--smoke] [--reps N] [--only NAME] [--no-swipl]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "somkb/engine/engine.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Program {
  std::string name;  // shown in the table
  std::string file;  // in programs/
  long size;         // full run
  long smoke_size;   // --smoke
  std::string what;  // one line: what a run does
};

const std::vector<Program>& Programs() {
  static const std::vector<Program> programs = {
      {"nrev30", "nrev.pl", 20000, 50, "naive reverse of 30 elements, Size times (496 LI each)"},
      {"queens8", "queens.pl", 20, 1, "all 92 solutions of 8-queens, Size times"},
      {"tabling", "tabling.pl", 10000, 300,
       "tabled left-recursive path/2 from 20 sources, Size edges"},
      {"facts", "facts.pl", 1000000, 2000, "100k lookups by 1st + 100k by 2nd arg in Size facts"},
      {"aggregate", "aggregate.pl", 100000, 500,
       "findall/msort/sort/4/keysort/aggregate_all over Size facts"},
  };
  return programs;
}

fs::path ProgramsDir() {
  return fs::path(SOMKB_SOURCE_DIR) / "tests" / "bench" / "engine" / "programs";
}

long RssKb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, rss = 0;
  in >> pages >> rss;
  return rss * (sysconf(_SC_PAGESIZE) / 1024);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

struct Measurement {
  bool ok = false;
  std::string error;
  double setup_ms = 0;
  std::vector<double> run_ms;
  long rss_kb_delta = 0;
  std::string result;
};

// Writes the program, plus the generated fact table for facts.pl, to `dir`.
fs::path PrepareFile(const Program& p, long size, const fs::path& dir) {
  fs::path src = ProgramsDir() / p.file;
  if (p.file != "facts.pl") return src;
  fs::path out = dir / ("facts_" + std::to_string(size) + ".pl");
  std::ofstream f(out);
  std::ifstream in(src);
  f << in.rdbuf() << "\n";
  std::string buf;
  buf.reserve(1 << 20);
  for (long i = 1; i <= size; ++i) {
    buf += "fact(" + std::to_string(i) + ", " + std::to_string((i * 7919) % 1000003) + ").\n";
    if (buf.size() > (1 << 20) - 64) {
      f << buf;
      buf.clear();
    }
  }
  f << buf;
  return out;
}

Measurement RunSomkb(const fs::path& file, long size, int reps) {
  using somkb::engine::Engine;
  Measurement m;
  auto engine_or = Engine::Create();
  if (!engine_or.ok()) {
    m.error = engine_or.status().ToString();
    return m;
  }
  Engine& engine = **engine_or;
  long rss0 = RssKb();
  auto t0 = Clock::now();
  somkb::Status st = engine.ConsultFile(file);
  if (!st.ok()) {
    m.error = st.ToString();
    return m;
  }
  auto setup = engine.RunOnce("bench_setup(" + std::to_string(size) + ")");
  if (!setup.ok() || !*setup) {
    m.error = setup.ok() ? "bench_setup failed" : setup.status().ToString();
    return m;
  }
  m.setup_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  m.rss_kb_delta = RssKb() - rss0;
  for (int r = 0; r < reps; ++r) {
    auto a = Clock::now();
    auto q = engine.StartQuery("bench_run(" + std::to_string(size) + ", R)");
    if (!q.ok()) {
      m.error = q.status().ToString();
      return m;
    }
    auto more = q->Next();
    double ms = std::chrono::duration<double, std::milli>(Clock::now() - a).count();
    if (!more.ok() || !*more) {
      m.error = more.ok() ? "bench_run failed" : more.status().ToString();
      return m;
    }
    m.result = q->value("R").ToString();
    m.run_ms.push_back(ms);
  }
  m.ok = true;
  return m;
}

bool HaveSwipl() { return std::system("command -v swipl >/dev/null 2>&1") == 0; }

Measurement RunSwipl(const fs::path& file, long size, int reps) {
  Measurement m;
  fs::path harness = ProgramsDir() / "swipl_harness.pl";
  std::string cmd = "swipl '" + harness.string() + "' -- '" + file.string() + "' " +
                    std::to_string(size) + " " + std::to_string(reps) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    m.error = "cannot run swipl";
    return m;
  }
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) out.append(buf, n);
  int rc = pclose(pipe);
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("setup ", 0) == 0) {
      m.setup_ms = std::atof(line.c_str() + 6);
    } else if (line.rfind("run ", 0) == 0) {
      m.run_ms.push_back(std::atof(line.c_str() + 4));
    } else if (line.rfind("rss_kb_delta ", 0) == 0) {
      m.rss_kb_delta = std::atol(line.c_str() + 13);
    } else if (line.rfind("result ", 0) == 0) {
      m.result = line.substr(7);
    }
  }
  m.ok = rc == 0 && static_cast<int>(m.run_ms.size()) == reps;
  if (!m.ok) m.error = "swipl exited " + std::to_string(rc) + ": " + out.substr(0, 300);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false, use_swipl = true;
  int reps = 5;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--smoke") {
      smoke = true;
    } else if (a == "--no-swipl") {
      use_swipl = false;
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::cerr << "usage: somkb_bench_engine [--smoke] [--reps N] [--only NAME] [--no-swipl]\n";
      return 2;
    }
  }
  if (smoke) reps = std::min(reps, 2);
  if (use_swipl && !HaveSwipl()) {
    std::cout << "swipl not found on PATH (apt-get install swi-prolog-core): somkb only\n";
    use_swipl = false;
  }
  fs::path tmp = fs::temp_directory_path() / ("somkb_bench_engine_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  std::printf("%-10s %8s %12s %12s %9s %11s %11s  %s\n", "program", "size", "somkb_ms", "swipl_ms",
              "vs_swipl", "setup_ms", "swi_setup", "result check");
  int errors = 0;
  for (const Program& p : Programs()) {
    if (!only.empty() && p.name != only) continue;
    long size = smoke ? p.smoke_size : p.size;
    fs::path file = PrepareFile(p, size, tmp);
    Measurement s = RunSomkb(file, size, reps);
    Measurement w;
    if (use_swipl) w = RunSwipl(file, size, reps);
    if (!s.ok) {
      std::printf("%-10s %8ld  somkb error: %s\n", p.name.c_str(), size, s.error.c_str());
      ++errors;
      continue;
    }
    double sm = Median(s.run_ms);
    double wm = w.ok ? Median(w.run_ms) : 0;
    std::string check = !use_swipl ? "(no swipl)"
                        : !w.ok    ? "swipl error: " + w.error
                        : s.result == w.result
                            ? "same result " + s.result
                            : "MISMATCH somkb " + s.result + " swipl " + w.result;
    std::printf("%-10s %8ld %12.2f %12.2f %8.2fx %11.1f %11.1f  %s\n", p.name.c_str(), size, sm, wm,
                w.ok && sm > 0 ? wm / sm : 0.0, s.setup_ms, w.ok ? w.setup_ms : 0.0, check.c_str());
    if (p.name == "nrev30" && sm > 0) {
      double li = 496.0 * static_cast<double>(size);
      std::printf("           LIPS: somkb %.1f M", li / sm / 1000.0);
      if (w.ok && wm > 0) std::printf(", swipl %.1f M", li / wm / 1000.0);
      std::printf("\n");
    }
    if (p.name == "facts") {
      std::printf("           memory per clause: somkb %.0f bytes", 1024.0 * s.rss_kb_delta / size);
      if (w.ok) std::printf(", swipl %.0f bytes", 1024.0 * w.rss_kb_delta / size);
      std::printf(" (resident set growth over load / %ld clauses)\n", size);
    }
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  std::printf(
      "median of %d runs each; vs_swipl = swipl_ms / somkb_ms (above 1: faster than swipl)\n",
      reps);
  return errors == 0 ? 0 : 1;
}
