// SPDX-License-Identifier: BSD-3-Clause
//
// server_load: the figures of issue 5, printed (never asserted). Loopback
// only: it starts a server in this process on a private socket over a
// durable KB holding the generated demo kitchen, then
//  1. asks the paper query from --clients concurrent clients, --asks each,
//     and prints throughput and p50/p99 latency (send to "done" line), next
//     to the same query run in-process without the socket (the peer);
//  2. tells --tell-batches batches of --batch triples, each acknowledged only
//     once durable, and prints triples/s.
// Bounded: every phase stops at --max-seconds. With --socket it drives a
// server that is already running instead (phase 1 only).
#include <stdlib.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>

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
  size_t i = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

struct Args {
  int clients = 16;
  int asks = 2000;
  int tell_batches = 50;
  int batch = 1000;
  double max_seconds = 120;
  size_t workers = 0;
  std::string socket;
  std::string kitchen = std::string(SOMKB_SOURCE_DIR) + "/data/kitchen.ttl";
};

int AskPhase(const Args& a, const std::string& socket, double inproc_p50_us) {
  std::vector<std::vector<double>> lat(static_cast<size_t>(a.clients));
  std::atomic<int> errors{0}, empty{0};
  auto deadline = Clock::now() + std::chrono::duration<double>(a.max_seconds);
  auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < a.clients; ++c) {
    threads.emplace_back([&, c] {
      auto client = Client::Connect(socket);
      if (!client.ok()) {
        std::fprintf(stderr, "connect: %s\n", client.status().ToString().c_str());
        ++errors;
        return;
      }
      AskRequest req;
      req.query = kPaperQuery;
      auto& mine = lat[static_cast<size_t>(c)];
      mine.reserve(static_cast<size_t>(a.asks));
      for (int i = 0; i < a.asks && Clock::now() < deadline; ++i) {
        auto s = Clock::now();
        auto r = (*client)->Ask(req, [](const nlohmann::ordered_json&) { return true; });
        mine.push_back(std::chrono::duration<double, std::micro>(Clock::now() - s).count());
        if (!r.ok()) {
          if (errors++ == 0) std::fprintf(stderr, "ask: %s\n", r.status().ToString().c_str());
        } else if (*r == 0) {
          ++empty;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::vector<double> all;
  for (auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  double p50 = Percentile(all, 0.5), p99 = Percentile(all, 0.99);
  std::printf(
      "asks: %d clients x %d paper queries: %zu asks in %.2f s = %.0f asks/s; "
      "latency p50 %.1f us, p99 %.1f us, max %.1f us; errors %d, no-solution %d\n",
      a.clients, a.asks, all.size(), wall, static_cast<double>(all.size()) / wall, p50, p99,
      all.empty() ? 0.0 : *std::max_element(all.begin(), all.end()), errors.load(), empty.load());
  if (inproc_p50_us > 0)
    std::printf(
        "peer: the same query in-process (no socket, 1 thread) p50 %.1f us; socket p50 / "
        "in-process p50 = %.2f\n",
        inproc_p50_us, p50 / inproc_p50_us);
  std::printf("goal: >= 20000 asks/s and p99 < 5000 us on 2 cores\n");
  return errors.load() == 0 ? 0 : 1;
}

int TellPhase(const Args& a, const std::string& socket) {
  auto client = Client::Connect(socket);
  if (!client.ok()) return 1;
  std::vector<double> lat;
  auto deadline = Clock::now() + std::chrono::duration<double>(a.max_seconds);
  auto t0 = Clock::now();
  uint64_t told = 0;
  for (int b = 0; b < a.tell_batches && Clock::now() < deadline; ++b) {
    nlohmann::json triples = nlohmann::json::array();
    for (int i = 0; i < a.batch; ++i) {
      std::string s = "http://knowrob.org/kb/knowrob.owl#LoadCup_" + std::to_string(b) + "_" +
                      std::to_string(i);
      triples.push_back({s, "knowrob:widthOfObject", 0.08 + 1e-6 * i});
    }
    auto s = Clock::now();
    auto r = (*client)->Call({{"op", "tell"}, {"triples", std::move(triples)}});
    lat.push_back(std::chrono::duration<double, std::milli>(Clock::now() - s).count());
    if (!r.ok()) {
      std::fprintf(stderr, "tell: %s\n", r.status().ToString().c_str());
      return 1;
    }
    told += (*r)["count"].get<uint64_t>();
  }
  double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "tells: %zu durable batches of %d triples: %llu triples in %.2f s = %.0f triples/s; "
      "ack latency p50 %.2f ms, p99 %.2f ms (goal >= 50000 triples/s)\n",
      lat.size(), a.batch, static_cast<unsigned long long>(told), wall,
      static_cast<double>(told) / wall, Percentile(lat, 0.5), Percentile(lat, 0.99));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"server_load: tell/ask throughput and latency over the Unix socket (loopback only)"};
  app.add_option("--clients", a.clients, "Concurrent ask clients")->check(CLI::Range(1, 256));
  app.add_option("--asks", a.asks, "Asks per client")->check(CLI::Range(1, 1000000));
  app.add_option("--tell-batches", a.tell_batches, "Durable tell batches")
      ->check(CLI::Range(0, 100000));
  app.add_option("--batch", a.batch, "Triples per tell batch")->check(CLI::Range(1, 100000));
  app.add_option("--max-seconds", a.max_seconds, "Upper bound of each phase")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--workers", a.workers, "Server ask workers (0: cores)");
  app.add_option("--socket", a.socket, "Drive this running server instead (asks only)");
  app.add_option("--kitchen", a.kitchen, "Kitchen KB to load (default data/kitchen.ttl)");
  CLI11_PARSE(app, argc, argv);

  if (!a.socket.empty()) return AskPhase(a, a.socket, 0);

  char tmpl[] = "/tmp/somkb-load-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) return 2;
  std::string dir = tmpl;
  int rc = 0;
  {
    auto kb = somkb::reason::KnowledgeBase::Open(dir + "/kb.db");
    if (!kb.ok()) {
      std::fprintf(stderr, "open: %s\n", kb.status().ToString().c_str());
      return 2;
    }
    auto load = (*kb)->Load(a.kitchen);
    if (!load.ok()) {
      std::fprintf(stderr, "load %s: %s (generate it with somkb_gen_kitchen --demo)\n",
                   a.kitchen.c_str(), load.status().ToString().c_str());
      return 2;
    }
    // The peer: the same query in-process, no socket.
    std::vector<double> inproc;
    for (int i = 0; i < 500; ++i) {
      auto s = Clock::now();
      auto r = (*kb)->AskAll(kPaperQuery);
      inproc.push_back(std::chrono::duration<double, std::micro>(Clock::now() - s).count());
      if (!r.ok() || r->empty()) {
        std::fprintf(stderr, "paper query in-process: %s\n",
                     r.ok() ? "no solution on this kitchen" : r.status().ToString().c_str());
        return 2;
      }
    }
    somkb::server::KbBackend backend(kb->get());
    somkb::server::ServerOptions o;
    o.socket_path = dir + "/kb.sock";
    o.workers = a.workers;
    auto server = somkb::server::Server::Start(&backend, o);
    if (!server.ok()) {
      std::fprintf(stderr, "server: %s\n", server.status().ToString().c_str());
      return 2;
    }
    std::printf("server_load: kitchen %s (%llu triples read), %u cores\n", a.kitchen.c_str(),
                static_cast<unsigned long long>(load->rdf.triples_read),
                std::thread::hardware_concurrency());
    rc |= AskPhase(a, o.socket_path, Percentile(inproc, 0.5));
    if (a.tell_batches > 0) rc |= TellPhase(a, o.socket_path);
    (*server)->RequestStop();
    (void)(*server)->Wait();
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return rc;
}
