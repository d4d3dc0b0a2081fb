// SPDX-License-Identifier: BSD-3-Clause
//
// Figures for the store (issue 2), printed, never asserted:
//   bulk load of a generated N-Triples file into SQLite, end to end, against
//   `rapper -c -i ntriples` on the same file in the same run; (s,p,?) point
//   lookup latency; (?,p,o) scan rate; reopen time; bytes per triple.
// Usage: somkb_store_bench [--triples N] [--runs R] [--dir DIR]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "somkb/store/rdf_io.h"
#include "somkb/store/triple_store.h"

namespace {

using namespace somkb::store;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// CPU seconds (user + system) of this process (all threads) or of its
// waited-for children. The machine is shared, so CPU time is quoted beside wall time.
double CpuSeconds(int who) {
  rusage ru{};
  getrusage(who, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
         (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

long ResidentBytes() {
  long pages = 0, resident = 0;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
  std::fclose(f);
  return resident * sysconf(_SC_PAGESIZE);
}

const std::string kMap = "http://knowrob.org/kb/ias_semantic_map.owl#";
const std::string kKr = "http://knowrob.org/kb/knowrob.owl#";
const std::string kType = "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>";
const std::string kFloat = "^^<http://www.w3.org/2001/XMLSchema#float>";

// A semantic-map-like data set: objects with classes and sizes, and timed
// perceptions of them with a pose matrix each (10 triples per object).
void Generate(const std::filesystem::path& file, long triples) {
  std::ofstream out(file);
  std::mt19937 rng(7);
  long objects = triples / 10;
  char buf[512];
  for (long i = 0; i < objects; ++i) {
    std::string obj = "<" + kMap + "Object_" + std::to_string(i) + ">";
    std::string per = "<" + kMap + "SemanticMapPerception_" + std::to_string(i) + ">";
    std::string rot = "<" + kMap + "RotationMatrix3D_" + std::to_string(i) + ">";
    out << obj << ' ' << kType << " <" << kKr << "Class" << (i % 60) << "> .\n";
    std::snprintf(buf, sizeof buf, "%s <%swidthOfObject> \"%.3f\"%s .\n", obj.c_str(), kKr.c_str(),
                  (rng() % 1000) / 1000.0, kFloat.c_str());
    out << buf;
    std::snprintf(buf, sizeof buf, "%s <%sdepthOfObject> \"%.3f\"%s .\n", obj.c_str(), kKr.c_str(),
                  (rng() % 1000) / 1000.0, kFloat.c_str());
    out << buf;
    std::snprintf(buf, sizeof buf, "%s <%sheightOfObject> \"%.3f\"%s .\n", obj.c_str(), kKr.c_str(),
                  (rng() % 1000) / 1000.0, kFloat.c_str());
    out << buf;
    out << obj << " <" << kKr << "properPhysicalParts> <" << kMap << "Object_" << rng() % objects
        << "> .\n";
    out << per << ' ' << kType << " <" << kKr << "SemanticMapPerception> .\n";
    out << per << " <" << kKr << "objectActedOn> " << obj << " .\n";
    out << per << " <" << kKr << "eventOccursAt> " << rot << " .\n";
    out << per << " <" << kKr << "startTime> <" << kMap << "timepoint_" << i / 10 << "> .\n";
    std::snprintf(buf, sizeof buf, "%s <%sm03> \"%.4f\"%s .\n", rot.c_str(), kKr.c_str(),
                  (rng() % 40000) / 10000.0, kFloat.c_str());
    out << buf;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--rss-open") {
    long before = ResidentBytes();
    auto k = TripleStore::Open(argv[2]);
    std::printf("%ld\n", k.ok() ? ResidentBytes() - before : -1L);
    return k.ok() ? 0 : 2;
  }
  long triples = 1000000;
  int runs = 3;
  std::filesystem::path dir;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--triples" && i + 1 < argc)
      triples = std::atol(argv[++i]);
    else if (a == "--runs" && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--dir" && i + 1 < argc)
      dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--triples N] [--runs R] [--dir DIR]\n", argv[0]);
      return 2;
    }
  }
  bool own_dir = dir.empty();
  if (own_dir)
    dir =
        std::filesystem::temp_directory_path() / ("somkb_store_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto nt = dir / "gen.nt";
  const auto db = dir / "kb.db";
  Generate(nt, triples);
  std::printf("store bench: %ld triples generated in %s (%.1f MB)\n", triples, nt.c_str(),
              std::filesystem::file_size(nt) / 1e6);

  // Peer: raptor2's own N-Triples parser, counting only.
  std::vector<double> rapper, rapper_cpu;
  std::string cmd = "rapper -q -c -i ntriples '" + nt.string() + "' >/dev/null 2>&1";
  for (int r = 0; r < runs; ++r) {
    double c0 = CpuSeconds(RUSAGE_CHILDREN);
    auto t0 = Clock::now();
    int rc = std::system(cmd.c_str());
    auto t1 = Clock::now();
    if (rc != 0) break;
    rapper.push_back(Seconds(t0, t1));
    rapper_cpu.push_back(CpuSeconds(RUSAGE_CHILDREN) - c0);
  }

  std::vector<double> loads, loads_cpu;
  for (int r = 0; r < runs; ++r) {
    double c0 = CpuSeconds(RUSAGE_SELF);
    std::filesystem::remove(db);
    std::filesystem::remove(db.string() + "-wal");
    std::filesystem::remove(db.string() + "-shm");
    auto t0 = Clock::now();
    auto kb = TripleStore::Open(db);
    if (!kb.ok()) {
      std::fprintf(stderr, "%s\n", kb.status().ToString().c_str());
      return 2;
    }
    auto rep = LoadRdfFile(kb->get(), nt);
    if (!rep.ok()) {
      std::fprintf(stderr, "%s\n", rep.status().ToString().c_str());
      return 2;
    }
    auto t1 = Clock::now();
    loads.push_back(Seconds(t0, t1));
    loads_cpu.push_back(CpuSeconds(RUSAGE_SELF) - c0);
  }
  double load_s = Median(loads), load_cpu = Median(loads_cpu);
  std::printf(
      "bulk load into SQLite (parse+intern+index+durable commit): median wall %.3f s = %.0f "
      "triples/s, "
      "cpu %.3f s = %.0f triples/cpu-s (goal >= 300000/s)\n",
      load_s, triples / load_s, load_cpu, triples / load_cpu);
  if (!rapper.empty()) {
    double rap = Median(rapper), rap_cpu = Median(rapper_cpu);
    std::printf(
        "rapper -c -i ntriples (parse and count only):              median wall %.3f s = %.0f "
        "triples/s, "
        "cpu %.3f s = %.0f triples/cpu-s\n",
        rap, triples / rap, rap_cpu, triples / rap_cpu);
    std::printf(
        "ratio somkb end-to-end / rapper parse-only: wall %.2f, cpu %.2f (below 1 = faster than "
        "rapper)\n",
        load_s / rap, load_cpu / rap_cpu);
  } else {
    std::printf("rapper not found: peer figure skipped\n");
  }

  // Reopen.
  // Resident growth of an open, measured in a freshly exec'd copy of this
  // program (this process's heap already holds the freed memory of the loads).
  long rss_growth = -1;
  {
    std::string rss_cmd = std::string("'") + argv[0] + "' --rss-open '" + db.string() + "'";
    if (std::FILE* p = popen(rss_cmd.c_str(), "r")) {
      if (std::fscanf(p, "%ld", &rss_growth) != 1) rss_growth = -1;
      pclose(p);
    }
  }
  std::vector<double> reopens, reopens_cpu;
  std::unique_ptr<TripleStore> kb;
  for (int r = 0; r < runs; ++r) {
    kb.reset();
    double c0 = CpuSeconds(RUSAGE_SELF);
    auto t0 = Clock::now();
    auto k = TripleStore::Open(db);
    auto t1 = Clock::now();
    if (!k.ok()) return 2;
    kb = std::move(k).value();
    reopens.push_back(Seconds(t0, t1));
    reopens_cpu.push_back(CpuSeconds(RUSAGE_SELF) - c0);
  }
  std::printf("reopen of the %ld-triple db: median wall %.3f s, cpu %.3f s (goal < 1 s)\n", triples,
              Median(reopens), Median(reopens_cpu));
  StoreStats st = kb->Stats();
  std::printf(
      "memory: %.1f bytes/triple by accounting (indexes + dictionary, %llu terms), %.1f by RSS "
      "growth of an open in a fresh process (incl. SQLite cache) (goal < 64); db file %.1f MB\n",
      static_cast<double>(st.memory_bytes) / st.quads, static_cast<unsigned long long>(st.terms),
      static_cast<double>(rss_growth) / st.quads, st.file_bytes / 1e6);

  // Point lookups (s, p, ?) on ids, and with the term conversions a reasoner does.
  Snapshot snap = kb->GetSnapshot();
  std::mt19937 rng(11);
  long objects = triples / 10;
  auto width = *snap.LookupIri(kKr + "widthOfObject");
  std::vector<TermId> subjects;
  std::vector<std::string> subject_iris;
  for (int i = 0; i < 20000; ++i) {
    subject_iris.push_back(kMap + "Object_" + std::to_string(rng() % objects));
    subjects.push_back(*snap.LookupIri(subject_iris.back()));
  }
  std::vector<double> ns_ids, ns_terms;
  std::size_t sink = 0;
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    auto t0 = Clock::now();
    QuadCursor c = snap.Match(QuadPattern{subjects[i], width, kAny, kAny});
    for (Quad q; c.Next(&q);) sink += q.o;
    auto t1 = Clock::now();
    ns_ids.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    auto t0 = Clock::now();
    auto s = snap.LookupIri(subject_iris[i]);
    auto p = snap.LookupIri(kKr + "widthOfObject");
    snap.Scan(QuadPattern{*s, *p, kAny, kAny}, [&](const Quad& q) {
      sink += snap.Get(q.o).value.size();
      return true;
    });
    auto t1 = Clock::now();
    ns_terms.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  std::sort(ns_ids.begin(), ns_ids.end());
  std::sort(ns_terms.begin(), ns_terms.end());
  std::printf("point lookup (s,p,?) by id, cursor: p50 %.0f ns, p99 %.0f ns (goal p50 < 1000 ns)\n",
              ns_ids[ns_ids.size() / 2], ns_ids[ns_ids.size() * 99 / 100]);
  std::printf(
      "point lookup (s,p,?) from IRIs to result term (2 Lookups + scan + Get): p50 %.0f ns, p99 "
      "%.0f ns\n",
      ns_terms[ns_terms.size() / 2], ns_terms[ns_terms.size() * 99 / 100]);

  // (?, p, o) scan: every perception.
  auto type = *snap.LookupIri("http://www.w3.org/1999/02/22-rdf-syntax-ns#type");
  auto perception = *snap.LookupIri(kKr + "SemanticMapPerception");
  std::vector<double> rates_cb, rates_cursor;
  for (int r = 0; r < std::max(runs, 5); ++r) {
    std::uint64_t n = 0;
    auto t0 = Clock::now();
    snap.Scan(QuadPattern{kAny, type, perception, kAny}, [&](const Quad& q) {
      sink += q.s;
      ++n;
      return true;
    });
    auto t1 = Clock::now();
    rates_cb.push_back(n / Seconds(t0, t1));
    n = 0;
    t0 = Clock::now();
    QuadCursor c = snap.Match(QuadPattern{kAny, type, perception, kAny});
    for (Quad q; c.Next(&q);) {
      sink += q.s;
      ++n;
    }
    t1 = Clock::now();
    rates_cursor.push_back(n / Seconds(t0, t1));
  }
  std::printf(
      "scan (?,p,o) %llu results: median %.1f M results/s by callback, %.1f M/s by cursor (goal >= "
      "10 M/s)\n",
      static_cast<unsigned long long>(snap.Count(QuadPattern{kAny, type, perception, kAny})),
      Median(rates_cb) / 1e6, Median(rates_cursor) / 1e6);
  if (sink == 42) std::printf("\n");
  kb.reset();
  if (own_dir) std::filesystem::remove_all(dir);
  return 0;
}
