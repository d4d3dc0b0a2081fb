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
//    --pairs-every-th ask all pairs holds(in_ContGeneric(X, Y)).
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
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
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

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

double Ms(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void Print(const char* what, const std::vector<double>& v) {
  std::printf(
      "%-34s n %7zu  p50 %8.3f ms  p99 %8.3f ms  max %8.3f ms  over 5 ms %zu\n", what, v.size(),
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
    std::vector<double> tell_ms, visible_ms, after_ms, between_ms, pairs_ms, floor_ms;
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
        std::vector<double> mine_after, mine_between, mine_pairs;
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
          if (pairs) {
            req.query = "findall(X-Y, holds(in_ContGeneric(X, Y)), L), length(L, N)";
          } else if (i % 2 == 0) {
            req.query = kPaperQuery;
          } else {
            req.query = "holds(in_ContGeneric('" + objects[rng() % objects.size()] + "', B))";
          }
          const uint64_t now_acks = acks.load();
          auto t0 = Clock::now();
          auto n = (*c)->Ask(req, [](const nlohmann::ordered_json&) { return true; });
          const double ms = Ms(t0);
          if (!n.ok()) return fail("ask", n.status());
          if (pairs) {
            mine_pairs.push_back(ms);
          } else {
            (now_acks != seen_acks ? mine_after : mine_between).push_back(ms);
          }
          seen_acks = now_acks;
        }
        std::lock_guard<std::mutex> lock(mu);
        after_ms.insert(after_ms.end(), mine_after.begin(), mine_after.end());
        between_ms.insert(between_ms.end(), mine_between.begin(), mine_between.end());
        pairs_ms.insert(pairs_ms.end(), mine_pairs.begin(), mine_pairs.end());
      });
    }
    for (auto& t : threads) t.join();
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
    Print("ask right after a tell", after_ms);
    Print("ask between tells", between_ms);
    Print("all pairs holds (findall)", pairs_ms);
    if (!floor_ms.empty()) {
      Print("disk floor (4 KiB + fdatasync)", floor_ms);
      std::printf(
          "tell minus floor: p50 %.3f ms p99 %.3f ms; tell to visible p99 minus floor p99 %.3f "
          "ms\n",
          Percentile(tell_ms, 0.5) - Percentile(floor_ms, 0.5),
          Percentile(tell_ms, 0.99) - Percentile(floor_ms, 0.99),
          Percentile(visible_ms, 0.99) - Percentile(floor_ms, 0.99));
    }
    const double asks = static_cast<double>(after_ms.size() + between_ms.size() + pairs_ms.size());
    std::printf("asks/s %.0f, tells/s %.1f, errors %d\n", asks / seconds,
                static_cast<double>(tell_ms.size()) / seconds, errors.load());
    rc = errors.load() == 0 ? 0 : 1;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return rc;
}
