// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers for the server tests that serve a real knowledge base: a server in a
// child process (so a test can kill it), connecting while it starts, and the
// solutions of one ask.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/server.h"

namespace somkb::server::testing {

// A server over the file KB `db` in a child process, killed or stopped by the
// caller. With max_file_bytes > 0 it may not write a file past that size
// (EFBIG, as ENOSPC on a full disk). The child exits 3/4/5 when the KB does
// not open, the server does not start, or it stops with an error.
inline pid_t ForkKbServer(const std::string& db,
                          const std::string& sock,
                          uint64_t max_file_bytes = 0) {
  pid_t pid = fork();
  if (pid != 0) return pid;
  if (max_file_bytes > 0) {
    signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails instead of killing
    rlimit rl{max_file_bytes, max_file_bytes};
    setrlimit(RLIMIT_FSIZE, &rl);
  }
  auto kb = reason::KnowledgeBase::Open(db);
  if (!kb.ok()) _exit(3);
  KbBackend backend(kb->get());
  ServerOptions o;
  o.socket_path = sock;
  o.workers = 2;
  auto s = Server::Start(&backend, o);
  if (!s.ok()) _exit(4);
  Server::InstallSignalHandlers(s->get());
  Status st = (*s)->Wait();
  _exit(st.ok() ? 0 : 5);
}

// A client of the server child `pid` once it listens; null when the child
// exited first or did not listen within the timeout (generous: a cold start
// under sanitizers on a loaded machine takes seconds).
inline std::unique_ptr<Client> ConnectWhileAlive(const std::string& path,
                                                 pid_t pid,
                                                 int timeout_s = 60) {
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    auto c = Client::Connect(path);
    if (c.ok()) return std::move(c).value();
    if (waitpid(pid, nullptr, WNOHANG) == pid) return nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return nullptr;
}

// The solutions of `a` on `c`; *err gets the ask's status (OK when it
// succeeded); without err a failed ask fails the test.
inline std::vector<nlohmann::json> AskAll(Client& c, const AskRequest& a, Status* err = nullptr) {
  std::vector<nlohmann::json> out;
  auto r = c.Ask(a, [&](const nlohmann::ordered_json& s) {
    out.push_back(nlohmann::json(s));
    return true;
  });
  if (err != nullptr)
    *err = r.ok() ? Status::Ok() : r.status();
  else
    EXPECT_TRUE(r.ok()) << a.query << ": " << r.status();
  return out;
}

}  // namespace somkb::server::testing
