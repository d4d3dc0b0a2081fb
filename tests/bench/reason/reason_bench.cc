// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of issue 4, printed (never asserted):
//  - the paper query on generated kitchens of N objects x P perceptions:
//    p50 / p99 per query (goal: p50 < 100 us at 100 objects, < 1 ms at 10,000);
//  - holds(in_ContGeneric(X, Y), T) over all pairs (goal < 50 ms at 10,000),
//    cold (first query at that time builds the world state and its index) and warm;
//  - the same queries run by swipl on the same data with KnowRob-style rules
//    (tools/bench_reason_swipl/bench_reason.pl), in the same run, ratio printed.
// Usage: somkb_reason_bench [--sizes 100,1000,10000] [--perceptions 10]
//        [--iters 2000] [--pairs-iters 5] [--swipl swipl|none] [--swipl-pairs-max 1000] [--smoke]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "kitchen_gen/kitchen_gen.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/store/snapshot.h"

namespace {

using Clock = std::chrono::steady_clock;
using somkb::reason::KnowledgeBase;

const char* kPaper =
    "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
    "knowrob:openingTrajectory, Traj), findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), "
    "Points)";

// CPU time of this (single-threaded) process, in milliseconds.
double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

std::string QuoteAtom(std::string_view a) {
  std::string out = "'";
  for (char c : a) {
    if (c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out + "'";
}

// The KB's triples as t(S, P, O) facts for the swipl peer.
bool WriteFacts(const KnowledgeBase& kb, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) return false;
  auto& store = const_cast<KnowledgeBase&>(kb).store();
  const somkb::store::Snapshot snap = store.GetSnapshot();
  auto term = [&](somkb::store::TermId id) {
    somkb::store::TermView v = snap.Get(id);
    if (v.is_literal()) {
      return "literal(type(" + QuoteAtom(v.datatype) + "," + QuoteAtom(v.value) + "))";
    }
    return QuoteAtom(v.value);
  };
  snap.Scan(somkb::store::QuadPattern{}, [&](const somkb::store::Quad& q) {
    out << "t(" << term(q.s) << "," << term(q.p) << "," << term(q.o) << ").\n";
    return true;
  });
  return static_cast<bool>(out);
}

struct SwiplResult {
  bool ok = false;
  double p50_us = 0, p99_us = 0, pairs_ms = -1;
  long pairs = -1;
};

SwiplResult RunSwipl(const std::string& swipl,
                     const std::filesystem::path& facts,
                     int iters,
                     bool pairs) {
  SwiplResult r;
  const std::string script =
      std::string(SOMKB_SOURCE_DIR) + "/tools/bench_reason_swipl/bench_reason.pl";
  const std::string cmd = swipl + " -q " + script + " " + facts.string() + " " +
                          std::to_string(iters) + " " + (pairs ? "1" : "0") + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char line[512];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    long sols = 0;
    if (std::sscanf(line, "paper_us %lf %lf %ld", &r.p50_us, &r.p99_us, &sols) == 3) r.ok = true;
    std::sscanf(line, "allpairs_ms %lf %ld", &r.pairs_ms, &r.pairs);
  }
  r.ok = (pclose(p) == 0) && r.ok;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes = {100, 1000, 10000};
  int perceptions = 10;
  int iters = 2000;
  std::string swipl = "swipl";
  long swipl_pairs_max = 1000;
  int pairs_iters = 5;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--smoke") {
      sizes = {100};
      perceptions = 3;
      iters = 50;
      swipl_pairs_max = 100;
    } else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(next());
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stol(s));
    } else if (a == "--perceptions") {
      perceptions = std::stoi(next());
    } else if (a == "--iters") {
      iters = std::stoi(next());
    } else if (a == "--swipl") {
      swipl = next();
    } else if (a == "--pairs-iters") {
      pairs_iters = std::stoi(next());
    } else if (a == "--swipl-pairs-max") {
      swipl_pairs_max = std::stol(next());
    } else {
      std::fprintf(stderr, "unknown option %s; see the comment at the top of reason_bench.cc\n",
                   a.c_str());
      return 2;
    }
  }
  const auto tmp =
      std::filesystem::temp_directory_path() / ("somkb_reason_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  std::printf("%8s %6s | %10s %10s | %10s %9s %10s %9s %8s | %10s %10s %8s | %8s\n", "objects",
              "percs", "paper p50", "p99 (us)", "pairs cold", "cold cpu", "warm (ms)", "warm cpu",
              "pairs", "swipl p50", "p99 (us)", "ratio", "swipl ms");
  for (long n : sizes) {
    somkb::kitchen_gen::GeneratorOptions opts;
    opts.num_objects = n;
    opts.perceptions_per_object = perceptions;
    opts.format = somkb::kitchen_gen::Format::kNTriples;
    std::ostringstream data;
    auto gen = somkb::kitchen_gen::WriteGeneratedKitchen(opts, data);
    if (!gen.ok()) {
      std::fprintf(stderr, "generator: %s\n", gen.status().ToString().c_str());
      return 2;
    }
    auto kb = KnowledgeBase::OpenMemory();
    if (!kb.ok() || !(*kb)->TellRdf(data.str(), "S").ok()) {
      std::fprintf(stderr, "could not load the generated kitchen of %ld objects\n", n);
      return 2;
    }
    // Warm-up builds the derived state (timeline, world state and index) once.
    auto first = (*kb)->AskAll(kPaper);
    if (!first.ok() || first->empty()) {
      std::fprintf(stderr, "paper query failed at %ld objects: %s\n", n,
                   first.ok() ? "no solution" : first.status().ToString().c_str());
      return 2;
    }
    std::vector<double> us;
    for (int i = 0; i < iters; ++i) {
      auto t0 = Clock::now();
      auto r = (*kb)->AskAll(kPaper);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      if (!r.ok()) return 2;
    }
    // All pairs at a past time (cold: a new world state) and again (warm).
    const std::string pairs_goal =
        "findall(X-Y, holds(in_ContGeneric(X, Y), 1700000300), L), length(L, N)";
    const double c0 = CpuMs();
    auto t0 = Clock::now();
    auto pr = (*kb)->AskAll(pairs_goal);
    const double cold_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double cold_cpu = CpuMs() - c0;
    // Wall time and this process's CPU time: on a shared, loaded machine the
    // wall figure includes waiting for a core, the CPU figure does not.
    std::vector<double> warm, warm_cpu;
    for (int i = 0; i < pairs_iters; ++i) {
      const double c1 = CpuMs();
      auto t1 = Clock::now();
      pr = (*kb)->AskAll(pairs_goal);
      warm.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t1).count());
      warm_cpu.push_back(CpuMs() - c1);
    }
    long pairs =
        (pr.ok() && !pr->empty()) ? static_cast<long>(pr->at(0).bindings.back().value.integer) : -1;
    SwiplResult sw;
    if (swipl != "none") {
      const auto facts = tmp / ("kitchen_" + std::to_string(n) + ".facts");
      if (WriteFacts(**kb, facts)) {
        const int sw_iters = n >= 10000 ? 5 : n >= 1000 ? 20 : 100;
        sw = RunSwipl(swipl, facts, std::min(sw_iters, iters), n <= swipl_pairs_max);
      }
    }
    const double p50 = Percentile(us, 0.5);
    std::printf(
        "%8ld %6d | %10.1f %10.1f | %10.2f %9.2f %10.2f %9.2f %8ld | %10.1f %10.1f %7.0fx | "
        "%8.1f\n",
        n, perceptions, p50, Percentile(us, 0.99), cold_ms, cold_cpu, Percentile(warm, 0.5),
        Percentile(warm_cpu, 0.5), pairs, sw.ok ? sw.p50_us : -1.0, sw.ok ? sw.p99_us : -1.0,
        sw.ok ? sw.p50_us / p50 : 0.0, sw.pairs_ms);
    std::fflush(stdout);
  }
  std::printf(
      "ratio = swipl paper p50 / somkb paper p50; swipl ms = its all-pairs time (-1: not run, "
      "sizes above --swipl-pairs-max); warm/cpu = median wall/CPU ms of --pairs-iters runs\n");
  std::filesystem::remove_all(tmp);
  return 0;
}
