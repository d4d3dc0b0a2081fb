// SPDX-License-Identifier: BSD-3-Clause
//
// Backend: what the socket server asks and tells. The product's backend is an
// adapter over reason::KnowledgeBase (kb_backend.h); tests use small fakes.
//
// Thread safety
// -------------
// Ask() and Stats() are called from several worker threads at once; each
// cursor is used by one thread at a time (possibly a different one for each
// Next() call, when a slow reader made the server park it). The write ops
// (Tell, Forget, Perceive, Load, Import) are called from the server's writer
// threads (ServerOptions::writers), possibly several at once for different
// connections: a backend serializes what it must, and may let concurrent
// writes share one sync (group commit); each returns only when its change is
// durable.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/server/protocol.h"

namespace somkb::server {

// An ask as the server hands it to the backend (limits already resolved).
struct AskSpec {
  std::string query;
  std::chrono::steady_clock::time_point deadline;  // DeadlineExceeded after this
  std::optional<double> time;                      // reference time, seconds since epoch
  bool text_format = false;                        // bindings as Prolog text strings
  uint64_t max_inferences = 0;                     // 0: the backend's default
  uint64_t max_memory_bytes = 0;                   // 0: the backend's default
  bool read_only = false;                          // the ask may not write the KB
  bool file_access = false;  // the ask may read/write files (serve --allow-file-access)
  // Set when the client went away or the server stops: stop as soon as possible.
  const std::atomic<bool>* cancel = nullptr;
};

// Iterates the solutions of one ask, lazily, on the snapshot taken by Ask().
class AskCursor {
 public:
  virtual ~AskCursor() = default;
  // Fills `out` with the next solution and returns true, returns false when
  // there are no more, or an error (DeadlineExceeded, ResourceExhausted,
  // Cancelled, or a Prolog exception) that ends the ask.
  virtual Result<bool> Next(Bindings* out) = 0;
  // The same, written as the solution's JSON object ({"X":...}, variables in
  // goal order, the bytes AppendSolution writes) appended to *out; nothing
  // appended when it returns false or an error. The default writes Next()'s
  // bindings; a backend may write its own values without building JSON
  // trees (a solution can be a list of thousands of pairs).
  virtual Result<bool> NextJson(std::string* out);
};

// What a write op did: `count` triples/clauses added or removed, and extra
// reply fields (e.g. {"perception": IRI}) merged into the done line.
struct WriteResult {
  uint64_t count = 0;
  nlohmann::json extra = nlohmann::json::object();
};

// The knowledge base behind a server.
class Backend {
 public:
  virtual ~Backend() = default;
  // Parses the goal (InvalidArgument with the position on a syntax error) and
  // returns a cursor over a consistent snapshot of the knowledge base.
  virtual Result<std::unique_ptr<AskCursor>> Ask(const AskSpec& spec) = 0;
  // The write ops; each returns only once its change is durable.
  virtual Result<WriteResult> Tell(const TellRequest& request) = 0;
  virtual Result<WriteResult> Forget(const ForgetRequest& request) = 0;
  virtual Result<WriteResult> Perceive(const PerceiveRequest& request) = 0;
  virtual Result<WriteResult> Load(const LoadRequest& request) = 0;
  // Imports a capture into the KB (protocol.h "import"). The default: this
  // backend cannot (Unimplemented, a bad_field reply naming what to do).
  virtual Result<WriteResult> Import(const ImportRequest& request);
  // Counts for {"op":"stats"} (triples per graph, terms, clauses...).
  virtual Result<nlohmann::json> Stats() = 0;
};

}  // namespace somkb::server
