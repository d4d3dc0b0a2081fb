// SPDX-License-Identifier: BSD-3-Clause
//
// Server: the tell/ask service of `somkb serve` on a Unix-domain stream
// socket (protocol.h). One I/O thread multiplexes every connection with
// epoll; a pool of workers runs asks in parallel; writer threads run the
// write ops (one at a time per connection, several connections' at once so
// the backend can group their syncs) and acknowledge each only when the
// backend says it is durable. Writes never queue behind asks (server.cc).
//
// Limits: a line longer than max_line_bytes closes that connection (after a
// too_large reply); a connection's unsent replies are bounded by
// max_output_bytes, beyond which its ask is parked (its worker freed) until
// the client reads; a client that reads nothing for write_stall_timeout is
// dropped. A client that disconnects mid-answer cancels its ask.
//
// Security: the socket is created mode 0600, in a directory that must not be
// world-writable unless it is sticky (/tmp); each peer's uid is checked with
// SO_PEERCRED against the server's effective uid. A lock file PATH.lock
// (flock) tells a live server from a stale socket left by a crash: the stale
// one is replaced, a live one is never stolen.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/server/backend.h"

namespace somkb::server {

// What a server listens on and the limits it enforces.
struct ServerOptions {
  std::string socket_path;        // required
  bool allow_other_uids = false;  // accept peers whose uid differs from ours
  size_t workers = 0;             // ask workers; 0: number of cores (at least 2)
  size_t writers = 4;             // writer threads (0 is taken as 1)
  int ask_nice = 0;               // ask workers' nice value above the server's (0..19)
  // An ask whose query text ran longer than this the last time it was asked
  // is slow: at most slow_ask_workers slow asks run at once (0: all workers
  // but one), so that quick asks always find a free worker instead of
  // queueing behind them. 0 turns the distinction off.
  uint32_t slow_ask_ms = 5;
  size_t slow_ask_workers = 0;
  size_t max_connections = 1024;
  size_t max_line_bytes = 16u << 20;     // one request line
  size_t max_output_bytes = 1u << 20;    // unsent reply bytes per connection before parking
  size_t max_pending_requests = 256;     // received, unstarted requests per connection
  uint32_t default_timeout_ms = 10'000;  // an ask without timeout_ms
  uint32_t max_timeout_ms = 600'000;     // ceiling for timeout_ms
  uint64_t max_inferences = 0;           // passed to the backend; 0: its default
  uint64_t max_memory_bytes = 0;         // passed to the backend; 0: its default
  // Refuse every write (tell, forget, perceive, load, import: error code
  // read_only) and run every ask read-only (AskRequest::read_only).
  bool read_only = false;
  // Let asks read and write files on the server's machine (rdf_load/1,2,
  // rdf_save/1,2); off, they raise a permission_error naming this flag.
  bool allow_file_access = false;
  std::chrono::milliseconds write_stall_timeout{30'000};
  std::chrono::milliseconds drain_timeout{10'000};  // on stop, for in-flight requests

  // Empty when usable, else what is wrong and how to fix it.
  std::string Validate() const;
};

// Counters, for stats and tests.
struct ServerCounters {
  uint64_t connections_accepted = 0;
  uint64_t connections_refused = 0;  // peer uid or connection limit
  uint64_t requests = 0;
  uint64_t errors = 0;
  uint64_t asks_cancelled = 0;  // client gone mid-answer
  uint64_t lines_too_large = 0;
  size_t open_connections = 0;
};

class Server {
 public:
  // Binds the socket and starts the threads. The backend must outlive the
  // server. Fails (with what to do) when the path is taken by a live server,
  // is not a socket, or lies in an unsafe directory.
  static Result<std::unique_ptr<Server>> Start(Backend* backend, ServerOptions options);

  // Stops (as RequestStop + Wait) if still running.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Begins an orderly stop: no new connections or requests, in-flight ones
  // finish and are flushed, then the socket file is removed. Async-signal-safe.
  void RequestStop();

  // Blocks until the server has stopped; returns the first fatal error, if any.
  Status Wait();

  const std::string& socket_path() const;
  ServerCounters counters() const;

  // Installs SIGINT/SIGTERM handlers that call RequestStop() on `server`, and
  // ignores SIGPIPE. For `somkb serve`; pass nullptr to restore the defaults.
  static void InstallSignalHandlers(Server* server);

  class Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace somkb::server
