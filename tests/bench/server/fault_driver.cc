// SPDX-License-Identifier: BSD-3-Clause
//
// server_faults: the load and fault figures of issue 13, printed (never
// asserted; tests/server/faults_test.cc keeps short versions). Each phase
// runs a server over a durable KB in a child process on a private socket:
//  mix    --clients clients (default 64) for --seconds mix asks (the paper
//         query, an all-pairs holds/2 ask, an rdf scan, an ask making atoms
//         never seen before) and tells (1 in 5); prints asks/s, tells/s,
//         p50/p99 per kind, the server's resident memory at start, middle
//         and end, its atom count at start and end, and the errors (goal: 0,
//         RSS and atoms flat). --asks-only: no tells, so a growth of RSS is
//         the asks' own (the told triples grow the store's page cache).
//  kill   --rounds rounds of 8 concurrent tell streams, the server killed
//         (SIGKILL) at a random moment; after each restart every acknowledged
//         tell must be there (prints rounds, tells, lost: goal 0).
//  disk   the server may not write files past the db size + 256 KiB
//         (RLIMIT_FSIZE: writes fail as on a full disk); tells until one is
//         refused, asks after it, then a restart without the limit (prints
//         the reply, acknowledged vs found: goal equal).
//  files  truncated, corrupted and newer-schema copies of a .db: the error
//         each gives (goal: names the file, no crash).
// --phase all (the default) runs them in this order.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/server.h"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
using nlohmann::ordered_json;
using somkb::server::AskRequest;
using somkb::server::Client;
namespace fs = std::filesystem;
namespace reason = somkb::reason;
namespace server = somkb::server;

constexpr const char* kPaperQuery =
    "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
    "knowrob:openingTrajectory, Traj), "
    "findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points)";
constexpr const char* kAllPairs = "aggregate_all(count, holds(on_Physical(_, _)), N)";
constexpr const char* kScan = "aggregate_all(count, rdf(_, rdf:type, _), N)";

struct Args {
  std::string phase = "all";
  int clients = 64;
  double seconds = 20;
  int rounds = 10;
  bool asks_only = false;
  std::string dir;
  std::string kitchen = std::string(SOMKB_SOURCE_DIR) + "/data/kitchen.ttl";
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

long RssKib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

pid_t ForkServer(const std::string& db,
                 const std::string& sock,
                 uint64_t max_file_bytes = 0,
                 size_t workers = 2) {
  pid_t pid = fork();
  if (pid != 0) return pid;
  if (max_file_bytes > 0) {
    signal(SIGXFSZ, SIG_IGN);
    rlimit rl{max_file_bytes, max_file_bytes};
    setrlimit(RLIMIT_FSIZE, &rl);
  }
  auto kb = reason::KnowledgeBase::Open(db);
  if (!kb.ok()) {
    std::fprintf(stderr, "server: %s\n", kb.status().ToString().c_str());
    _exit(3);
  }
  server::KbBackend backend(kb->get());
  server::ServerOptions o;
  o.socket_path = sock;
  o.workers = workers;
  auto s = server::Server::Start(&backend, o);
  if (!s.ok()) _exit(4);
  server::Server::InstallSignalHandlers(s->get());
  _exit((*s)->Wait().ok() ? 0 : 5);
}

std::unique_ptr<Client> ConnectTo(const std::string& path, pid_t pid) {
  auto end = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < end) {
    auto c = Client::Connect(path);
    if (c.ok()) return std::move(c).value();
    if (waitpid(pid, nullptr, WNOHANG) == pid) return nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return nullptr;
}

void Stop(pid_t pid) {
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
}

json Triples(const std::string& subject, int n) {
  json t = json::array();
  for (int k = 0; k < n; ++k)
    t.push_back({subject, "knowrob:somkbFaultTest", {{"literal", std::to_string(k)}}});
  return t;
}

int64_t CountInFile(const std::string& db) {
  auto kb = reason::KnowledgeBase::Open(db);
  if (!kb.ok()) return -1;
  auto all = (*kb)->AskAll("aggregate_all(count, rdf(_, knowrob:somkbFaultTest, _), N)");
  if (!all.ok() || all->size() != 1) return -1;
  return all->at(0).bindings[0].value.integer;
}

// The server's atom table size (statistics(atoms, N)), -1 when the ask fails.
long AtomCount(Client& client) {
  AskRequest req;
  req.query = "statistics(atoms, N)";
  long n = -1;
  auto r = client.Ask(req, [&](const ordered_json& sol) {
    n = sol["N"].get<long>();
    return true;
  });
  return r.ok() ? n : -1;
}

int MixPhase(const Args& a) {
  const std::string db = a.dir + "/mix.db", sock = a.dir + "/mix.sock";
  {
    auto kb = reason::KnowledgeBase::Open(db);
    if (!kb.ok() || !(*kb)->Load(a.kitchen).ok()) {
      std::fprintf(stderr, "mix: cannot load %s\n", a.kitchen.c_str());
      return 1;
    }
  }
  pid_t pid = ForkServer(db, sock, 0, 0);
  if (!ConnectTo(sock, pid)) return 1;
  const long rss0 = RssKib(pid);
  auto probe = ConnectTo(sock, pid);
  const long atoms0 = probe ? AtomCount(*probe) : -1;
  struct Lat {
    std::vector<double> paper, pairs, scan, fresh, tell;
  };
  std::vector<Lat> lat(static_cast<size_t>(a.clients));
  std::atomic<int> errors{0};
  const auto deadline = Clock::now() + std::chrono::duration<double>(a.seconds);
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < a.clients; ++c) {
    threads.emplace_back([&, c] {
      auto client = ConnectTo(sock, pid);
      if (!client) {
        ++errors;
        return;
      }
      std::mt19937 rng(static_cast<unsigned>(c));
      Lat& mine = lat[static_cast<size_t>(c)];
      for (int i = 0; Clock::now() < deadline; ++i) {
        const int pick = std::uniform_int_distribution<int>(a.asks_only ? 2 : 0, 9)(rng);
        const auto s = Clock::now();
        somkb::Status st;
        std::vector<double>* into;
        if (pick < 2) {
          auto r =
              client->Call({{"op", "tell"},
                            {"triples", Triples("http://knowrob.org/kb/knowrob.owl#Mix_" +
                                                    std::to_string(c) + "_" + std::to_string(i),
                                                5)}});
          st = r.ok() ? somkb::Status::Ok() : r.status();
          into = &mine.tell;
        } else if (pick == 9) {
          // Atoms no ask made before, in the goal text and built by it: a
          // service that never freed them would grow for ever.
          AskRequest req;
          const std::string tag = std::to_string(c) + "_" + std::to_string(i);
          req.query = "atom_concat(somkb_fresh_" + tag + ", '_', P), between(1, 20, K), " +
                      "atom_concat(P, K, A), atom_length(A, _), fail ; true";
          req.timeout_ms = 30000;
          auto r = client->Ask(req, [](const ordered_json&) { return true; });
          st = r.ok() ? somkb::Status::Ok() : r.status();
          into = &mine.fresh;
        } else {
          AskRequest req;
          req.query = pick < 6 ? kPaperQuery : pick < 8 ? kAllPairs : kScan;
          req.timeout_ms = 30000;
          auto r = client->Ask(req, [](const ordered_json&) { return true; });
          st = r.ok() ? somkb::Status::Ok() : r.status();
          into = pick < 6 ? &mine.paper : pick < 8 ? &mine.pairs : &mine.scan;
        }
        into->push_back(std::chrono::duration<double, std::milli>(Clock::now() - s).count());
        if (!st.ok() && errors++ == 0) std::fprintf(stderr, "mix: %s\n", st.ToString().c_str());
      }
    });
  }
  std::vector<long> rss_samples;
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    rss_samples.push_back(RssKib(pid));
  }
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const long rss1 = RssKib(pid);
  const long atoms1 = probe ? AtomCount(*probe) : -1;
  probe.reset();
  Stop(pid);
  Lat all;
  for (auto& l : lat) {
    all.paper.insert(all.paper.end(), l.paper.begin(), l.paper.end());
    all.pairs.insert(all.pairs.end(), l.pairs.begin(), l.pairs.end());
    all.scan.insert(all.scan.end(), l.scan.begin(), l.scan.end());
    all.fresh.insert(all.fresh.end(), l.fresh.begin(), l.fresh.end());
    all.tell.insert(all.tell.end(), l.tell.begin(), l.tell.end());
  }
  const size_t asks = all.paper.size() + all.pairs.size() + all.scan.size() + all.fresh.size();
  std::printf("mix: %d clients for %.1f s: %.0f asks/s, %.0f tells/s (5 triples each), errors %d\n",
              a.clients, wall, static_cast<double>(asks) / wall,
              static_cast<double>(all.tell.size()) / wall, errors.load());
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("  %-12s %7zu  p50 %8.2f ms  p99 %8.2f ms\n", name, v.size(), Percentile(v, 0.5),
                Percentile(v, 0.99));
  };
  row("paper query", all.paper);
  row("all pairs", all.pairs);
  row("rdf scan", all.scan);
  row("fresh atoms", all.fresh);
  row("tell", all.tell);
  const long mid = rss_samples.empty() ? rss0 : rss_samples[rss_samples.size() / 2];
  std::printf(
      "  server RSS: start %ld KiB, middle %ld KiB, end %ld KiB (end/middle %.2f; goal: flat "
      "within 10%%)\n",
      rss0, mid, rss1, mid > 0 ? static_cast<double>(rss1) / static_cast<double>(mid) : 0.0);
  std::printf("  server atoms: start %ld, end %ld (%zu asks made 22 new atoms each)\n", atoms0,
              atoms1, all.fresh.size());
  return errors.load() == 0 ? 0 : 1;
}

int KillPhase(const Args& a) {
  const std::string db = a.dir + "/kill.db", sock = a.dir + "/kill.sock";
  std::mt19937 rng(13);
  std::mutex mu;
  std::vector<std::string> acked;
  size_t lost = 0;
  for (int round = 0; round < a.rounds; ++round) {
    pid_t pid = ForkServer(db, sock);
    auto probe = ConnectTo(sock, pid);
    if (!probe) {
      std::printf("kill: round %d: the KB did not open after the kill\n", round);
      return 1;
    }
    std::set<std::string> seen;
    AskRequest q;
    q.query = "rdf(S, knowrob:somkbFaultTest, _)";
    q.timeout_ms = 60000;
    (void)probe->Ask(q, [&](const ordered_json& s) {
      seen.insert(s["S"].get<std::string>());
      return true;
    });
    for (const auto& s : acked) lost += seen.count(s) ? 0 : 1;
    probe.reset();
    std::atomic<bool> first{false};
    std::vector<std::thread> streams;
    for (int k = 0; k < 8; ++k) {
      streams.emplace_back([&, k] {
        auto c = ConnectTo(sock, pid);
        if (!c) return;
        for (int i = 0;; ++i) {
          const std::string s = "http://knowrob.org/kb/knowrob.owl#Kill_" + std::to_string(round) +
                                "_" + std::to_string(k) + "_" + std::to_string(i);
          if (!c->Call({{"op", "tell"}, {"triples", Triples(s, 5)}}).ok()) return;
          std::lock_guard<std::mutex> lock(mu);
          acked.push_back(s);
          first.store(true);
        }
      });
    }
    while (!first.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<int>(10, 300)(rng)));
    kill(pid, SIGKILL);
    for (auto& t : streams) t.join();
    waitpid(pid, nullptr, 0);
  }
  const int64_t found = CountInFile(db);
  std::printf(
      "kill -9: %d rounds of 8 tell streams, %zu acknowledged tells, %zu lost at restarts, "
      "%lld of %zu triples in the file at the end (goal: 0 lost)\n",
      a.rounds, acked.size(), lost, static_cast<long long>(found), acked.size() * 5);
  return lost == 0 && found >= static_cast<int64_t>(acked.size() * 5) ? 0 : 1;
}

int DiskPhase(const Args& a) {
  const std::string db = a.dir + "/disk.db", sock = a.dir + "/disk.sock";
  if (!reason::KnowledgeBase::Open(db).ok()) return 1;
  pid_t pid = ForkServer(db, sock, fs::file_size(db) + (256u << 10));
  auto c = ConnectTo(sock, pid);
  if (!c) return 1;
  int acked = 0;
  std::string refusal = "(none)";
  for (int i = 0; i < 20000; ++i) {
    auto r = c->Call(
        {{"op", "tell"},
         {"triples", Triples("http://knowrob.org/kb/knowrob.owl#Disk_" + std::to_string(i), 50)}});
    if (!r.ok()) {
      refusal = r.status().message();
      break;
    }
    ++acked;
  }
  AskRequest q;
  q.query = "aggregate_all(count, rdf(_, knowrob:somkbFaultTest, _), N)";
  int64_t seen = -1;
  auto r = c->Ask(q, [&](const ordered_json& s) {
    seen = s["N"].get<int64_t>();
    return true;
  });
  c.reset();
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const int64_t found = CountInFile(db);
  std::printf(
      "full disk: %d tells of 50 triples acknowledged, then the reply \"%s\"; an ask after "
      "it %s (%lld triples); after a restart without the limit %lld triples (goal: %d)\n",
      acked, refusal.c_str(), r.ok() ? "answered" : "failed", static_cast<long long>(seen),
      static_cast<long long>(found), acked * 50);
  return r.ok() && found == int64_t{acked} * 50 ? 0 : 1;
}

int FilesPhase(const Args& a) {
  const std::string good = a.dir + "/good.db";
  {
    auto kb = reason::KnowledgeBase::Open(good);
    if (!kb.ok()) return 1;
  }
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string header = bytes, pages = bytes;
  for (size_t i = 0; i < 100 && i < header.size(); ++i) header[i] = 'X';
  for (size_t i = 4096; i < pages.size(); ++i) pages[i] = static_cast<char>((i * 7919) & 0xff);
  const std::pair<std::string, std::string> cases[] = {
      {"truncated.db", bytes.substr(0, bytes.size() / 2)},
      {"header.db", header},
      {"pages.db", pages},
      {"empty-ish.db", bytes.substr(0, 50)},
  };
  int bad = 0;
  for (const auto& [name, content] : cases) {
    const std::string path = a.dir + "/" + name;
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    auto kb = reason::KnowledgeBase::Open(path);
    const bool named = !kb.ok() && kb.status().message().find(path) != std::string::npos;
    bad += named ? 0 : 1;
    std::printf("files: %-13s %s\n", name.c_str(),
                kb.ok() ? "OPENED (goal: an error)" : kb.status().message().c_str());
  }
  const std::string newer = a.dir + "/newer.db";
  fs::copy_file(good, newer, fs::copy_options::overwrite_existing);
  const std::string cmd =
      "sqlite3 '" + newer + "' \"INSERT OR REPLACE INTO meta VALUES('somkb.schema_version','99')\"";
  if (std::system(cmd.c_str()) == 0) {
    auto kb = reason::KnowledgeBase::Open(newer);
    bad += !kb.ok() && kb.status().message().find(newer) != std::string::npos ? 0 : 1;
    std::printf("files: %-13s %s\n", "newer.db",
                kb.ok() ? "OPENED (goal: an error)" : kb.status().message().c_str());
  } else {
    std::printf("files: newer.db skipped: the sqlite3 command is missing (tools/bootstrap)\n");
  }
  return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"server_faults: load and fault figures of the socket server (issue 13)"};
  app.add_option("--phase", a.phase, "mix, kill, disk, files or all")
      ->check(CLI::IsMember({"mix", "kill", "disk", "files", "all"}));
  app.add_option("--clients", a.clients, "Concurrent clients of the mix phase (default 64)");
  app.add_option("--seconds", a.seconds, "Length of the mix phase (default 20)");
  app.add_option("--rounds", a.rounds, "Kill rounds (default 10)");
  app.add_option("--kitchen", a.kitchen, "Turtle file the mix phase loads");
  app.add_flag("--asks-only", a.asks_only, "The mix phase sends asks only (no tells)");
  CLI11_PARSE(app, argc, argv);
  char tmpl[] = "/tmp/somkb-faults-XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (d == nullptr) return 1;
  a.dir = d;
  signal(SIGPIPE, SIG_IGN);
  int rc = 0;
  if (a.phase == "mix" || a.phase == "all") rc |= MixPhase(a);
  if (a.phase == "kill" || a.phase == "all") rc |= KillPhase(a);
  if (a.phase == "disk" || a.phase == "all") rc |= DiskPhase(a);
  if (a.phase == "files" || a.phase == "all") rc |= FilesPhase(a);
  std::error_code ec;
  fs::remove_all(a.dir, ec);
  return rc;
}
