// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of issue 12 (a live KB), printed (never asserted). For each size,
// a durable KB holding a generated kitchen of N objects x P perceptions:
//  - ask between tells: holds(in_ContGeneric(Obj, B)) for a random object,
//    several times between two tells (p50 / p99, microseconds);
//  - ask right after a tell: the first such ask after Perceive() of one
//    object (the object just perceived, at its new pose);
//  - tell of one perception, durable, and tell-to-visible (the tell plus
//    the first ask after it, which the KB guarantees sees it: checked);
//  - all pairs of in_ContGeneric now (the live state, with its overlay) and
//    at a past time, after the tells;
//  - resident memory per object (process RSS growth over the load / N);
//  - the peer, in the same run: the same loop with commit deltas disabled
//    (StoreOptions::max_delta_quads = 0), so every ask after a tell rebuilds
//    the derived state from scratch, as main did before issue 12;
//  - the floor of a durable tell: this disk's own fdatasync/fsync latency
//    (4 KiB appended, then synced, in the KB's directory), printed beside
//    the tell figures, which are also given minus it; and syncs per tell;
//  - --tellers K: K threads telling perceptions at once (group commit: how
//    many tells share one sync, tell p50/p99 and tells/s);
//  - --reopen: the KB closed and opened again: open time, first ask (builds
//    the derived state), memory per object after the reopen, ask p50/p99.
// Usage: somkb_live_bench [--sizes 100,1000,10000] [--perceptions 1]
//        [--tells 200] [--between 5] [--peer-tells 20] [--tellers 0]
//        [--reopen] [--memory] [--smoke]
// --memory: memory-only KBs (tells not durable: no fsync in the tell figures).
#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "kitchen_gen/kitchen_gen.h"
#include "somkb/reason/knowledge_base.h"

namespace {

using Clock = std::chrono::steady_clock;
using somkb::reason::KnowledgeBase;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

double Us(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// CPU time of this thread in microseconds: on a loaded, shared machine the
// wall figures include waiting for a core, these do not.
double CpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double RssMb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, rss = 0;
  in >> pages >> rss;
  return static_cast<double>(rss) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1 << 20);
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string Quote(const std::string& iri) { return "'" + iri + "'"; }

// The disk's own sync latency (us), the floor under any durable tell: a
// 4 KiB append then fdatasync (what SQLite's WAL commit does on Linux) or
// fsync, `n` times each, in `dir`.
struct SyncFloor {
  std::vector<double> fdatasync_us, fsync_us;
};
SyncFloor MeasureSyncFloor(const std::filesystem::path& dir, int n) {
  SyncFloor f;
  const auto file = dir / "sync_floor.bin";
  int fd = ::open(file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
  if (fd < 0) return f;
  std::vector<char> page(4096, 'x');
  for (int i = 0; i < 2 * n; ++i) {
    if (::write(fd, page.data(), page.size()) != static_cast<ssize_t>(page.size())) break;
    auto t0 = Clock::now();
    const int rc = i % 2 == 0 ? ::fdatasync(fd) : ::fsync(fd);
    if (rc != 0) break;
    (i % 2 == 0 ? f.fdatasync_us : f.fsync_us).push_back(Us(t0));
  }
  ::close(fd);
  std::filesystem::remove(file);
  return f;
}

struct Figures {
  std::vector<double> between, after, second, tell, visible;
  std::vector<double> between_cpu, after_cpu, tell_cpu;
  std::vector<double> idle, idle_cpu;  // an ask after a pause as long as a tell, without one
  double pairs_now_ms = 0, pairs_past_ms = 0;
  long pairs_now = -1, pairs_past = -1;
  double syncs_per_tell = 0;
  std::vector<double> floor;  // fdatasync of 4 KiB, one after each tell
  bool ok = true;
};

// Tells N-Triples text in commits of about 64 MB, split at line ends (the
// generator writes no blank nodes, so the pieces mean what the whole does):
// 100,000 objects x 10 perceptions is several GB of text, past what one
// parse of one string takes.
bool TellInChunks(KnowledgeBase& kb, const std::string& text) {
  constexpr size_t kChunk = 64u << 20;
  for (size_t at = 0; at < text.size();) {
    size_t end = std::min(text.size(), at + kChunk);
    if (end < text.size()) {
      const size_t nl = text.find('\n', end);
      end = nl == std::string::npos ? text.size() : nl + 1;
    }
    auto st = kb.TellRdf(std::string_view(text).substr(at, end - at), "S");
    if (!st.ok()) {
      std::fprintf(stderr, "tell: %s\n", st.ToString().c_str());
      return false;
    }
    at = end;
  }
  return true;
}

// K threads each telling `each` perceptions of its own object, at once.
struct Tellers {
  std::vector<double> tell;
  double seconds = 0, commits_per_sync = 0;
  bool ok = true;
};
Tellers RunTellers(KnowledgeBase& kb, const std::vector<std::string>& objects, int k, int each) {
  Tellers t;
  const auto s0 = kb.store().Stats();
  std::vector<std::vector<double>> mine(static_cast<size_t>(k));
  std::vector<std::thread> threads;
  std::atomic<bool> ok{true};
  auto t0 = Clock::now();
  for (int r = 0; r < k; ++r) {
    threads.emplace_back([&, r] {
      const std::string& obj = objects[static_cast<size_t>(r) * objects.size() / k];
      std::array<double, 16> pose = {1, 0, 0, 0.1 * r, 0, 1, 0, 0.2, 0, 0, 1, 0.1, 0, 0, 0, 1};
      for (int i = 0; i < each; ++i) {
        pose[3] += 0.001;
        auto c0 = Clock::now();
        if (!kb.Perceive(obj, pose, WallSeconds()).ok()) ok = false;
        mine[static_cast<size_t>(r)].push_back(Us(c0));
      }
    });
  }
  for (auto& th : threads) th.join();
  t.seconds = Us(t0) / 1e6;
  for (const auto& m : mine) t.tell.insert(t.tell.end(), m.begin(), m.end());
  const auto s1 = kb.store().Stats();
  t.commits_per_sync = static_cast<double>(s1.commits - s0.commits) /
                       std::max<double>(1, static_cast<double>(s1.syncs - s0.syncs));
  t.ok = ok.load();
  return t;
}

// The tell/ask loop on one KB. `tells` perceptions of random objects.
Figures Run(KnowledgeBase& kb,
            const std::vector<std::string>& objects,
            int tells,
            int between,
            const std::filesystem::path* floor_dir) {
  Figures f;
  const auto stats0 = kb.store().Stats();
  std::mt19937 rng(12);
  std::uniform_int_distribution<size_t> pick(0, objects.size() - 1);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  auto ask = [&](const std::string& obj) {
    auto r = kb.AskAll("findall(B, holds(in_ContGeneric(" + Quote(obj) + ", B)), Bs)");
    if (!r.ok()) {
      std::fprintf(stderr, "ask: %s\n", r.status().ToString().c_str());
      f.ok = false;
    }
  };
  for (int i = 0; i < tells && f.ok; ++i) {
    for (int k = 0; k < between; ++k) {
      const std::string& obj = objects[pick(rng)];
      auto t0 = Clock::now();
      const double c0 = CpuUs();
      ask(obj);
      f.between_cpu.push_back(CpuUs() - c0);
      f.between.push_back(Us(t0));
    }
    {
      // The peer of the ask after a tell: an ask after the same pause (a
      // durable tell waits for the disk), no tell: caches go cold alike.
      const double pause_us = f.tell.empty() ? 1000.0 : f.tell.back();
      std::this_thread::sleep_for(std::chrono::duration<double, std::micro>(pause_us));
      const std::string& other = objects[pick(rng)];
      auto t0 = Clock::now();
      const double c0 = CpuUs();
      ask(other);
      f.idle_cpu.push_back(CpuUs() - c0);
      f.idle.push_back(Us(t0));
    }
    const std::string& obj = objects[pick(rng)];
    auto pose_r = kb.AskAll("object_pose_at_time(" + Quote(obj) + ", now, P)");
    if (!pose_r.ok() || pose_r->empty()) {
      f.ok = false;
      break;
    }
    std::array<double, 16> pose{};
    const auto& list = pose_r->at(0).bindings.back().value.args;
    for (size_t j = 0; j < 16 && j < list.size(); ++j) pose[j] = list[j].real;
    pose[3] += jitter(rng);
    pose[7] += jitter(rng);
    auto t0 = Clock::now();
    const double c0 = CpuUs();
    auto told = kb.Perceive(obj, pose, WallSeconds());
    f.tell_cpu.push_back(CpuUs() - c0);
    const double tell_us = Us(t0);
    if (!told.ok()) {
      std::fprintf(stderr, "perceive: %s\n", told.status().ToString().c_str());
      f.ok = false;
      break;
    }
    auto t1 = Clock::now();
    const double c1 = CpuUs();
    ask(obj);
    f.after_cpu.push_back(CpuUs() - c1);
    const double after_us = Us(t1);
    auto t2 = Clock::now();
    ask(obj);
    f.second.push_back(Us(t2));
    f.tell.push_back(tell_us);
    if (floor_dir != nullptr) {
      // The disk's own sync, right after the tell, under the same load.
      SyncFloor one = MeasureSyncFloor(*floor_dir, 1);
      f.floor.insert(f.floor.end(), one.fdatasync_us.begin(), one.fdatasync_us.end());
    }
    f.after.push_back(after_us);
    f.visible.push_back(tell_us + after_us);
    // The ask after the tell saw it (the KB's guarantee, checked here).
    auto seen = kb.AskAll("latest_detection_of_instance(" + Quote(obj) + ", D)");
    if (!seen.ok() || seen->empty() || seen->at(0).bindings.back().value.text != *told) {
      std::fprintf(stderr, "the perception %s was not visible after its tell\n", told->c_str());
      f.ok = false;
    }
  }
  const auto stats1 = kb.store().Stats();
  f.syncs_per_tell = static_cast<double>(stats1.syncs - stats0.syncs) /
                     std::max<double>(1, static_cast<double>(f.tell.size()));
  auto pairs = [&](const std::string& when, double* ms, long* n) {
    auto t0 = Clock::now();
    auto r = kb.AskAll("findall(X-Y, holds(in_ContGeneric(X, Y), " + when + "), L), length(L, N)");
    *ms = Us(t0) / 1000;
    if (r.ok() && !r->empty()) *n = static_cast<long>(r->at(0).bindings.back().value.integer);
  };
  // Each twice: the first at a past time builds that state; the second is
  // the figure (the live state after the tells, with its overlay, at "now").
  pairs("now", &f.pairs_now_ms, &f.pairs_now);
  pairs("now", &f.pairs_now_ms, &f.pairs_now);
  pairs("1700000300", &f.pairs_past_ms, &f.pairs_past);
  pairs("1700000300", &f.pairs_past_ms, &f.pairs_past);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes = {100, 1000, 10000};
  int perceptions = 1, tells = 200, between = 5, peer_tells = 20, tellers = 0;
  bool memory = false, reopen = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : "0"; };
    if (a == "--smoke") {
      sizes = {100};
      tells = 10;
      peer_tells = 3;
      between = 2;
    } else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(next());
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stol(s));
    } else if (a == "--perceptions") {
      perceptions = std::stoi(next());
    } else if (a == "--tells") {
      tells = std::stoi(next());
    } else if (a == "--between") {
      between = std::stoi(next());
    } else if (a == "--tellers") {
      tellers = std::stoi(next());
    } else if (a == "--reopen") {
      reopen = true;
    } else if (a == "--memory") {
      memory = true;
    } else if (a == "--peer-tells") {
      peer_tells = std::stoi(next());
    } else {
      std::fprintf(stderr, "unknown option %s; see the comment at the top of live_bench.cc\n",
                   a.c_str());
      return 2;
    }
  }
  const auto tmp =
      std::filesystem::temp_directory_path() / ("somkb_live_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  SyncFloor floor;
  if (!memory) {
    floor = MeasureSyncFloor(tmp, 200);
    std::printf(
        "disk sync floor in %s (4 KiB append + sync, 200 each): fdatasync p50 %.0f us p99 %.0f "
        "us max %.0f us; fsync p50 %.0f us p99 %.0f us\n",
        tmp.c_str(), Percentile(floor.fdatasync_us, 0.5), Percentile(floor.fdatasync_us, 0.99),
        Percentile(floor.fdatasync_us, 1.0), Percentile(floor.fsync_us, 0.5),
        Percentile(floor.fsync_us, 0.99));
    std::printf(
        "store: SQLite WAL, synchronous=FULL: one WAL sync per commit or per group of concurrent "
        "commits; checkpoints on a background thread\n");
  }
  std::printf("%7s %5s %4s | %9s %9s | %9s %9s %6s | %9s %9s | %9s | %8s %8s | %7s %7s | %9s %9s\n",
              "objects", "percs", "kind", "betw p50", "p99 (us)", "after p50", "p99 (us)", "ratio",
              "tell p50", "p99 (us)", "visib p99", "pairs now", "past ms", "load s", "MB/kobj",
              "peer after", "p99 (us)");
  int rc = 0;
  for (long n : sizes) {
    somkb::kitchen_gen::GeneratorOptions opts;
    opts.num_objects = n;
    opts.perceptions_per_object = perceptions;
    opts.format = somkb::kitchen_gen::Format::kNTriples;
    std::ostringstream data;
    if (auto gen = somkb::kitchen_gen::WriteGeneratedKitchen(opts, data); !gen.ok()) {
      std::fprintf(stderr, "generator: %s\n", gen.status().ToString().c_str());
      return 2;
    }
    const std::string text = std::move(data).str();  // one copy of several GB, not two
    Figures peer;
    Figures live;
    double load_s = 0, mb_per_kobj = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const bool is_peer = pass == 1;
      if (is_peer && peer_tells == 0) break;
      const auto db = tmp / ("kb_" + std::to_string(n) + (is_peer ? "_peer" : "") + ".db");
      somkb::reason::KbOptions ko;
      if (is_peer) ko.store.max_delta_quads = 0;
      const double rss0 = RssMb();
      auto t0 = Clock::now();
      auto kb = memory ? KnowledgeBase::OpenMemory(ko) : KnowledgeBase::Open(db, ko);
      if (!kb.ok() || !TellInChunks(**kb, text)) {
        std::fprintf(stderr, "could not load the generated kitchen of %ld objects\n", n);
        return 2;
      }
      auto objs = (*kb)->AskAll(
          "findall(O, (object_detection(O, 1.0e12, _), object_extents(O, _, _, _)), L)");
      if (!objs.ok() || objs->empty()) {
        std::fprintf(stderr, "listing the objects failed: %s\n",
                     objs.ok() ? "no solution" : objs.status().ToString().c_str());
        return 2;
      }
      if (!is_peer) {
        load_s = Us(t0) / 1e6;
        mb_per_kobj = (RssMb() - rss0) * 1000.0 / static_cast<double>(n);
      }
      std::vector<std::string> objects;
      for (const auto& v : objs->at(0).bindings.back().value.args) objects.push_back(v.text);
      if (objects.empty()) {
        std::fprintf(stderr, "the kitchen of %ld objects has no perceived object\n", n);
        return 2;
      }
      Figures f =
          Run(**kb, objects, is_peer ? peer_tells : tells, between, memory ? nullptr : &tmp);
      if (!f.ok) rc = 1;
      (is_peer ? peer : live) = std::move(f);
      if (!is_peer && tellers > 0) {
        Tellers t = RunTellers(**kb, objects, tellers, std::max(1, tells / tellers));
        if (!t.ok) rc = 1;
        std::printf(
            "%7ld objects, %d tellers at once (%zu tells): tell p50 %.1f us p99 %.1f us, %.0f "
            "tells/s, %.2f commits per sync\n",
            n, tellers, t.tell.size(), Percentile(t.tell, 0.5), Percentile(t.tell, 0.99),
            static_cast<double>(t.tell.size()) / std::max(1e-9, t.seconds), t.commits_per_sync);
      }
      if (!is_peer && reopen && !memory) {
        kb->reset();
        malloc_trim(0);
        const double rss1 = RssMb();
        auto r0 = Clock::now();
        auto again = KnowledgeBase::Open(db, ko);
        if (!again.ok()) {
          std::fprintf(stderr, "reopen: %s\n", again.status().ToString().c_str());
          return 2;
        }
        const double open_s = Us(r0) / 1e6;
        auto a0 = Clock::now();
        auto first = (*again)->AskAll("holds(in_ContGeneric(" + Quote(objects[0]) + ", B))");
        const double first_s = Us(a0) / 1e6;
        if (!first.ok()) rc = 1;
        const double mb = (RssMb() - rss1) * 1000.0 / static_cast<double>(n);
        std::mt19937 rng(5);
        std::vector<double> asks;
        for (int i = 0; i < 200; ++i) {
          auto q0 = Clock::now();
          auto r = (*again)->AskAll("holds(in_ContGeneric(" +
                                    Quote(objects[rng() % objects.size()]) + ", B))");
          asks.push_back(Us(q0));
          if (!r.ok()) rc = 1;
        }
        std::printf(
            "        reopen: open %.2f s, first ask %.2f s (derived state), then ask p50 %.1f us "
            "p99 %.1f us; %.2f MB per 1,000 objects after the reopen\n",
            open_s, first_s, Percentile(asks, 0.5), Percentile(asks, 0.99), mb);
      }
    }
    const double b50 = Percentile(live.between, 0.5);
    std::printf(
        "%7ld %5d %4s | %9.1f %9.1f | %9.1f %9.1f %5.2fx | %9.1f %9.1f | %9.1f | %8.2f %8.2f | "
        "%7.2f %7.2f | %9.1f %9.1f\n",
        n, perceptions, "live", b50, Percentile(live.between, 0.99), Percentile(live.after, 0.5),
        Percentile(live.after, 0.99), b50 > 0 ? Percentile(live.after, 0.5) / b50 : 0.0,
        Percentile(live.tell, 0.5), Percentile(live.tell, 0.99), Percentile(live.visible, 0.99),
        live.pairs_now_ms, live.pairs_past_ms, load_s, mb_per_kobj, Percentile(peer.after, 0.5),
        Percentile(peer.after, 0.99));
    std::printf("%7s %5s %4s | %9.1f %9.1f | %9.1f %9.1f %5.2fx | %9.1f %9.1f |\n", "", "", "cpu",
                Percentile(live.between_cpu, 0.5), Percentile(live.between_cpu, 0.99),
                Percentile(live.after_cpu, 0.5), Percentile(live.after_cpu, 0.99),
                Percentile(live.after_cpu, 0.5) / std::max(1e-9, Percentile(live.between_cpu, 0.5)),
                Percentile(live.tell_cpu, 0.5), Percentile(live.tell_cpu, 0.99));
    std::printf(
        "        ask after a pause as long as the tell, no tell: p50 %.1f us p99 %.1f us (cpu p50 "
        "%.1f p99 %.1f); after-tell p50 / after-pause p50 = %.2f\n",
        Percentile(live.idle, 0.5), Percentile(live.idle, 0.99), Percentile(live.idle_cpu, 0.5),
        Percentile(live.idle_cpu, 0.99),
        Percentile(live.after, 0.5) / std::max(1e-9, Percentile(live.idle, 0.5)));
    std::printf(
        "        all pairs in_ContGeneric (warm): now %.2f ms (peer, no overlay: %.2f ms), past "
        "%.2f ms (peer %.2f ms)\n",
        live.pairs_now_ms, peer.pairs_now_ms, live.pairs_past_ms, peer.pairs_past_ms);
    if (!memory) {
      std::printf(
          "        disk floor beside the tells (a 4 KiB fdatasync after each): p50 %.1f us p99 "
          "%.1f "
          "us; tell minus floor: p50 %.1f us p99 %.1f us; tell to visible p99 minus floor p99 "
          "%.1f us; %.2f syncs per tell\n",
          Percentile(live.floor, 0.5), Percentile(live.floor, 0.99),
          Percentile(live.tell, 0.5) - Percentile(live.floor, 0.5),
          Percentile(live.tell, 0.99) - Percentile(live.floor, 0.99),
          Percentile(live.visible, 0.99) - Percentile(live.floor, 0.99), live.syncs_per_tell);
    }
    std::printf(
        "        second ask after a tell p50 %.1f us p99 %.1f us; pairs now %ld, at 1700000300 "
        "%ld; peer pairs now %ld\n",
        Percentile(live.second, 0.5), Percentile(live.second, 0.99), live.pairs_now,
        live.pairs_past, peer.pairs_now);
    std::fflush(stdout);
  }
  std::printf(
      "kind live = wall time, cpu = this thread's CPU time of the same operations;\n"
      "ratio = after-tell p50 / between-tells p50 (goal <= 2x; after p99 <= 1 ms at 10,000);\n"
      "visib = durable tell + first ask after it (goal p99 <= 5 ms); peer = every ask after a\n"
      "tell rebuilds the derived state (commit deltas off), as before issue 12; MB/kobj = RSS\n"
      "growth over open+load+first ask per 1,000 objects (store, dictionary and derived state)\n");
  std::filesystem::remove_all(tmp);
  return rc;
}
