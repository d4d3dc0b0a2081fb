// SPDX-License-Identifier: BSD-3-Clause
//
// somkb_live_socket: the issue-12 driver over the socket, printed (never
// asserted). It starts a server in this process on a private socket over a
// durable KB holding a generated kitchen of --objects objects, then for
// --seconds runs at once
//  - --robots robots, each telling a perception of its own object at --hz
//    (op perceive, acknowledged once durable); after each acknowledgement
//    the robot asks latest_detection_of_instance for its object and checks
//    it sees the new perception (tell-to-visible = ack + that ask);
//  - --clients clients asking, in turn, the paper query and
//    holds(in_ContGeneric(Obj, B)) of a random object, and every
//    --pairs-every-th ask all pairs holds(in_ContGeneric(X, Y)) (timed until
//    its reply line is here, unparsed; the client's JSON parse of the line
//    is printed apart: it is the client's cost, not the KB's).
// Figures per kind of ask (paper query, one object's containers, all pairs),
// after a tell and between tells, and the first two joined as before.
// A client's ask is "after a tell" when some tell was acknowledged since its
// previous ask started, else "between tells". Clients ask back to back
// (a closed loop: with more clients than cores an ask waits for the asks
// queued before it, so its latency is about clients / throughput), or with
// --ask-hz each at that rate (an open loop, as planners ask), where the
// latency is the server's own. Beside the tells, a thread appends 4 KiB and
// fdatasyncs it in the KB's directory at --hz (the disk's own floor under
// the same load), printed with the tell figures minus it.
// Usage: somkb_live_socket [--objects 10000] [--robots 10] [--hz 10] [--clients 16]
//        [--ask-hz 0] [--seconds 10] [--pairs-every 200] [--workers 0] [--ask-nice 0]
//        [--slow-ask-ms 5] [--memory]
#include <fcntl.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "kitchen_gen/kitchen_gen.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/server.h"

namespace {

using Clock = std::chrono::steady_clock;
using somkb::server::AskRequest;
using somkb::server::Client;

constexpr const char* kPaperQuery =
    "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
    "knowrob:openingTrajectory, Traj), "
    "findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points).";

// The kinds of asks the clients send, printed apart.
enum Kind : size_t { kPaper, kHoldsOne, kAllPairs, kKinds };
constexpr const char* kKindNames[kKinds] = {"paper query", "holds(in_ContGeneric(O, B))",
                                            "all pairs"};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

// CPU time of the calling thread / of the whole process, in milliseconds.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}
double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double Ms(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void Print(const char* what, const std::vector<double>& v) {
  std::printf(
      "%-44s n %7zu  p50 %8.3f ms  p99 %8.3f ms  max %8.3f ms  over 5 ms %zu\n", what, v.size(),
      Percentile(v, 0.5), Percentile(v, 0.99),
      v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()),
      static_cast<size_t>(std::count_if(v.begin(), v.end(), [](double x) { return x > 5; })));
}

}  // namespace

int main(int argc, char** argv) {
  long objects_n = 10000;
  int robots = 10, clients = 16, pairs_every = 200;
  double hz = 10, seconds = 10, ask_hz = 0;
  double slow_ask_ms = -1;
  size_t workers = 0;
  int ask_nice = 0;
  bool memory = false;
  CLI::App app{"somkb_live_socket: robots telling perceptions while clients ask (issue 12)"};
  app.add_option("--objects", objects_n, "Objects of the generated kitchen")
      ->check(CLI::Range(100L, 1000000L));
  app.add_option("--robots", robots, "Robots, one object each")->check(CLI::Range(0, 256));
  app.add_option("--hz", hz, "Perceptions per second per robot")->check(CLI::Range(0.1, 1000.0));
  app.add_option("--clients", clients, "Asking clients")->check(CLI::Range(0, 256));
  app.add_option("--ask-hz", ask_hz, "Asks per second per client (0: back to back)")
      ->check(CLI::Range(0.0, 100000.0));
  app.add_option("--slow-ask-ms", slow_ask_ms,
                 "Server's ServerOptions::slow_ask_ms (negative: its default)");
  app.add_option("--seconds", seconds, "Duration")->check(CLI::Range(0.5, 3600.0));
  app.add_option("--pairs-every", pairs_every, "Every n-th ask of a client is all pairs (0: none)");
  app.add_option("--workers", workers, "Server ask workers (0: cores)");
  app.add_option("--ask-nice", ask_nice, "Ask workers' nice value above the server's")
      ->check(CLI::Range(0, 19));
  app.add_flag("--memory", memory, "A memory-only KB (tells not durable)");
  CLI11_PARSE(app, argc, argv);

  char tmpl[] = "/tmp/somkb-live-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) return 2;
  const std::string dir = tmpl;
  int rc = 0;
  {
    somkb::kitchen_gen::GeneratorOptions opts;
    opts.num_objects = objects_n;
    opts.perceptions_per_object = 1;
    opts.format = somkb::kitchen_gen::Format::kNTriples;
    std::ostringstream data;
    if (auto g = somkb::kitchen_gen::WriteGeneratedKitchen(opts, data); !g.ok()) return 2;
    auto kb = memory ? somkb::reason::KnowledgeBase::OpenMemory()
                     : somkb::reason::KnowledgeBase::Open(dir + "/kb.db");
    if (!kb.ok() || !(*kb)->TellRdf(data.str(), "S").ok()) {
      std::fprintf(stderr, "could not load the generated kitchen\n");
      return 2;
    }
    auto listed = (*kb)->AskAll(
        "findall(O, (object_detection(O, 1.0e12, _), object_extents(O, _, _, _)), L)");
    if (!listed.ok() || listed->empty()) return 2;
    std::vector<std::string> objects;
    for (const auto& v : listed->at(0).bindings.back().value.args) objects.push_back(v.text);
    if (objects.size() < static_cast<size_t>(robots) || objects.empty()) return 2;
    (void)(*kb)->AskAll("holds(in_ContGeneric(X, Y))");  // builds the derived state once

    somkb::server::KbBackend backend(kb->get());
    somkb::server::ServerOptions o;
    o.socket_path = dir + "/kb.sock";
    o.workers = workers;
    o.ask_nice = ask_nice;
    if (slow_ask_ms >= 0) o.slow_ask_ms = static_cast<uint32_t>(slow_ask_ms);
    auto server = somkb::server::Server::Start(&backend, o);
    if (!server.ok()) {
      std::fprintf(stderr, "server: %s\n", server.status().ToString().c_str());
      return 2;
    }
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    std::atomic<uint64_t> acks{0};
    std::atomic<int> errors{0};
    std::mutex mu;
    std::vector<double> tell_ms, visible_ms, floor_ms, pairs_parse_ms;
    // Per query kind, after a tell [0] and between tells [1].
    std::array<std::array<std::vector<double>, 2>, kKinds> asked;
    size_t pairs_bytes = 0;
    double clients_cpu_ms = 0, parse_cpu_ms = 0;
    const double cpu0 = ProcessCpuMs();
    auto fail = [&](const char* what, const somkb::Status& s) {
      if (errors++ < 5) std::fprintf(stderr, "%s: %s\n", what, s.ToString().c_str());
    };
    std::vector<std::thread> threads;
    if (!memory) {
      threads.emplace_back([&] {
        const std::string file = dir + "/sync_floor.bin";
        int fd = ::open(file.c_str(), O_CREAT | O_WRONLY | O_TRUNC | O_CLOEXEC, 0600);
        if (fd < 0) return;
        std::vector<char> page(4096, 'x');
        std::vector<double> mine;
        auto next = Clock::now();
        while (Clock::now() < deadline) {
          next +=
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1 / hz));
          if (::write(fd, page.data(), page.size()) != static_cast<ssize_t>(page.size())) break;
          auto t0 = Clock::now();
          if (::fdatasync(fd) != 0) break;
          mine.push_back(Ms(t0));
          std::this_thread::sleep_until(next);
        }
        ::close(fd);
        std::lock_guard<std::mutex> lock(mu);
        floor_ms = std::move(mine);
      });
    }
    for (int r = 0; r < robots; ++r) {
      threads.emplace_back([&, r] {
        auto c = Client::Connect(o.socket_path);
        if (!c.ok()) return fail("connect", c.status());
        const std::string& obj = objects[static_cast<size_t>(r) * objects.size() / robots];
        std::vector<double> mine_tell, mine_visible;
        auto next = Clock::now();
        for (int i = 0; Clock::now() < deadline; ++i) {
          next +=
              std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1 / hz));
          nlohmann::json pose = {1, 0, 0, 0.1 * r + 0.001 * (i % 10), 0, 1, 0, 0.2, 0, 0, 1, 0.1, 0,
                                 0, 0, 1};
          auto t0 = Clock::now();
          auto told = (*c)->Call({{"op", "perceive"}, {"object", obj}, {"pose", pose}});
          if (!told.ok()) return fail("perceive", told.status());
          mine_tell.push_back(Ms(t0));
          ++acks;
          const std::string iri = (*told)["perception"].get<std::string>();
          AskRequest seen;
          seen.query = "latest_detection_of_instance('" + obj + "', D)";
          std::string got;
          auto n = (*c)->Ask(seen, [&](const nlohmann::ordered_json& s) {
            got = s.at("D").get<std::string>();
            return true;
          });
          if (!n.ok()) return fail("visibility ask", n.status());
          if (got != iri) {
            fail("visibility", somkb::InternalError("the tell of " + iri + " was not visible"));
          }
          mine_visible.push_back(Ms(t0));
          std::this_thread::sleep_until(next);
        }
        std::lock_guard<std::mutex> lock(mu);
        tell_ms.insert(tell_ms.end(), mine_tell.begin(), mine_tell.end());
        visible_ms.insert(visible_ms.end(), mine_visible.begin(), mine_visible.end());
      });
    }
    for (int k = 0; k < clients; ++k) {
      threads.emplace_back([&, k] {
        auto c = Client::Connect(o.socket_path);
        if (!c.ok()) return fail("connect", c.status());
        std::mt19937 rng(static_cast<unsigned>(k));
        std::array<std::array<std::vector<double>, 2>, kKinds> mine;
        std::vector<double> mine_parse;
        size_t mine_bytes = 0;
        double mine_cpu = -ThreadCpuMs(), mine_parse_cpu = 0;
        uint64_t seen_acks = acks.load();
        // Paced clients start spread over one period, not all at once.
        auto next = Clock::now() +
                    std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                        ask_hz > 0 ? (k + 0.5) / (clients * ask_hz) : 0));
        for (int i = 0; Clock::now() < deadline; ++i) {
          if (ask_hz > 0) {
            std::this_thread::sleep_until(next);
            next += std::chrono::duration_cast<Clock::duration>(
                std::chrono::duration<double>(1 / ask_hz));
          }
          AskRequest req;
          // Spread over the clients, so that paced clients do not ask all
          // pairs at the same instant.
          const bool pairs =
              pairs_every > 0 &&
              (i + k * pairs_every / std::max(clients, 1)) % pairs_every == pairs_every - 1;
          const Kind kind = pairs ? kAllPairs : i % 2 == 0 ? kPaper : kHoldsOne;
          if (pairs) {
            req.query = "findall(X-Y, holds(in_ContGeneric(X, Y)), L), length(L, N)";
          } else if (kind == kPaper) {
            req.query = kPaperQuery;
          } else {
            req.query = "holds(in_ContGeneric('" + objects[rng() % objects.size()] + "', B))";
          }
          const uint64_t now_acks = acks.load();
          auto t0 = Clock::now();
          std::string line;
          // All pairs: the time until the whole reply is here; the client's
          // own JSON parse of it is timed apart (it is no cost of the KB).
          auto n = pairs ? (*c)->AskRaw(req,
                                        [&](std::string_view l) {
                                          line = l;
                                          return true;
                                        })
                         : (*c)->Ask(req, [](const nlohmann::ordered_json&) { return true; });
          const double ms = Ms(t0);
          if (!n.ok()) return fail("ask", n.status());
          mine[kind][now_acks != seen_acks ? 0 : 1].push_back(ms);
          if (pairs) {
            auto p0 = Clock::now();
            const double c0 = ThreadCpuMs();
            auto parsed = nlohmann::ordered_json::parse(line, nullptr, false);
            mine_parse_cpu += ThreadCpuMs() - c0;
            mine_parse.push_back(Ms(p0));
            mine_bytes += line.size();
            if (parsed.is_discarded() || !parsed["solution"]["N"].is_number()) {
              fail("all pairs", somkb::InternalError("the reply is not a solution with N"));
            }
          }
          seen_acks = now_acks;
        }
        mine_cpu += ThreadCpuMs();
        std::lock_guard<std::mutex> lock(mu);
        clients_cpu_ms += mine_cpu;
        parse_cpu_ms += mine_parse_cpu;
        for (size_t q = 0; q < kKinds; ++q) {
          for (size_t w = 0; w < 2; ++w) {
            asked[q][w].insert(asked[q][w].end(), mine[q][w].begin(), mine[q][w].end());
          }
        }
        pairs_parse_ms.insert(pairs_parse_ms.end(), mine_parse.begin(), mine_parse.end());
        pairs_bytes += mine_bytes;
      });
    }
    for (auto& t : threads) t.join();
    const double process_cpu_ms = ProcessCpuMs() - cpu0;
    (*server)->RequestStop();
    (void)(*server)->Wait();
    std::printf(
        "somkb_live_socket: %ld objects (%zu perceived), %d robots x %.0f Hz, %d clients, %.0f s, "
        "%s KB, %u cores, ask nice +%d, clients %s\n",
        objects_n, objects.size(), robots, hz, clients, seconds, memory ? "memory" : "durable",
        std::thread::hardware_concurrency(), ask_nice,
        ask_hz > 0 ? (std::to_string(ask_hz) + " Hz each").c_str() : "back to back");
    Print("tell (perceive, acknowledged)", tell_ms);
    Print("tell to visible (ack + ask)", visible_ms);
    auto joined = [&](size_t w, bool with_pairs) {
      std::vector<double> all;
      for (size_t q = 0; q < kKinds; ++q) {
        if (q == kAllPairs && !with_pairs) continue;
        all.insert(all.end(), asked[q][w].begin(), asked[q][w].end());
      }
      return all;
    };
    Print("ask right after a tell", joined(0, false));
    Print("ask between tells", joined(1, false));
    for (size_t q = 0; q < kKinds; ++q) {
      Print(("  " + std::string(kKindNames[q]) + ", after a tell").c_str(), asked[q][0]);
      Print(("  " + std::string(kKindNames[q]) + ", between tells").c_str(), asked[q][1]);
    }
    std::vector<double> pairs_ms = asked[kAllPairs][0];
    pairs_ms.insert(pairs_ms.end(), asked[kAllPairs][1].begin(), asked[kAllPairs][1].end());
    Print("all pairs holds (reply received)", pairs_ms);
    Print("  client's JSON parse of it", pairs_parse_ms);
    if (!pairs_ms.empty()) {
      std::printf("all pairs reply: %.0f kB\n",
                  static_cast<double>(pairs_bytes) / 1e3 / static_cast<double>(pairs_ms.size()));
    }
    if (!floor_ms.empty()) {
      Print("disk floor (4 KiB + fdatasync)", floor_ms);
      std::printf(
          "tell minus floor: p50 %.3f ms p99 %.3f ms; tell to visible p99 minus floor p99 %.3f "
          "ms\n",
          Percentile(tell_ms, 0.5) - Percentile(floor_ms, 0.5),
          Percentile(tell_ms, 0.99) - Percentile(floor_ms, 0.99),
          Percentile(visible_ms, 0.99) - Percentile(floor_ms, 0.99));
    }
    const double asks = static_cast<double>(joined(0, true).size() + joined(1, true).size());
    std::printf("asks/s %.0f (", asks / seconds);
    for (size_t q = 0; q < kKinds; ++q) {
      std::printf("%s%s %.0f", q > 0 ? ", " : "", kKindNames[q],
                  static_cast<double>(asked[q][0].size() + asked[q][1].size()) / seconds);
    }
    std::printf("), tells/s %.1f, errors %d\n", static_cast<double>(tell_ms.size()) / seconds,
                errors.load());
    // On a loaded machine wall times include waiting for a core; CPU does not.
    // With only asking clients (--robots 0) the process's CPU minus theirs is
    // the server's.
    std::printf(
        "CPU per ask: process %.3f ms, of it the asking clients' own %.3f ms (their JSON parse "
        "of all pairs %.3f ms per all-pairs ask); the rest (server, robots) %.3f ms\n",
        process_cpu_ms / std::max(asks, 1.0), clients_cpu_ms / std::max(asks, 1.0),
        parse_cpu_ms / std::max<double>(1, static_cast<double>(pairs_ms.size())),
        (process_cpu_ms - clients_cpu_ms) / std::max(asks, 1.0));
    rc = errors.load() == 0 ? 0 : 1;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return rc;
}
