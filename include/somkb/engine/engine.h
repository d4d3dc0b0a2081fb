// SPDX-License-Identifier: BSD-3-Clause
//
// An Engine holds a consulted Prolog program (rules, facts, operators, flags
// and foreign predicates) and runs goals over it. A Query is one running goal:
// it yields solutions one at a time as bindings of the goal's named variables.
//
// Thread safety: one Engine may run many Queries in parallel threads; each
// Query has its own machine state (heap, trail, choicepoints) and is used by
// one thread at a time. The program is shared: assert/retract/consult are
// serialized by a lock and follow the logical update view (a running call
// sees the clauses as they were when it started). Foreign predicates must be
// registered before queries start running.
#pragma once

#include <any>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/engine/builtin.h"
#include "somkb/engine/term.h"

namespace somkb::engine {

namespace internal {
class Program;
class Machine;
}  // namespace internal

// Where a diagnostic points: 1-based line and column; file may be "<text>".
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

// A problem found while consulting: syntax errors, failed directives, ...
struct Diagnostic {
  enum class Severity { kWarning, kError };
  Severity severity = Severity::kError;
  SourceLocation location;
  std::string message;
  // "file:line:column: error: message".
  std::string ToString() const;
};

// Per-query budgets. Exceeding one raises error(resource_error(R), _) inside
// the query (catchable by catch/3): R is inferences, time, memory or cancelled.
struct QueryLimits {
  uint64_t max_inferences = 0;                // 0: unlimited
  std::chrono::milliseconds timeout{0};       // wall time; 0: unlimited
  size_t max_memory_bytes = size_t{1} << 30;  // heap + trail + choicepoints
  const std::atomic<bool>* cancel = nullptr;  // set to true to stop the query
};

struct QueryOptions {
  QueryLimits limits;
  std::any user_context;           // handed to foreign predicates (CallContext::user_context)
  std::ostream* output = nullptr;  // write/format output; nullptr: std::cout
  // Variables of the goal text bound before it runs, e.g. {"T", OwnedTerm::Float(12.5)}.
  std::vector<std::pair<std::string, OwnedTerm>> bindings;
  // An isolated query changes nothing that other queries see: the builtins
  // that change the program (assert/asserta/assertz, retract/retractall,
  // abolish, dynamic, discontiguous, multifile, table, op/3,
  // set_prolog_flag/2, create_prolog_flag/3, consult/1, ensure_loaded/1)
  // raise error(permission_error(modify, program, Name/Arity), _), and its
  // nb_setval/2 globals are its own. Servers run their asks isolated.
  bool isolated = false;
  // Whether the query may open files and URLs (open/3,4, http_open/3); without
  // it they raise error(permission_error(access, source_sink, F), _).
  bool file_access = true;
};

struct EngineOptions {
  bool load_library = true;  // consult the bundled Prolog library (lists, aggregation, ...)
};

class Engine;

// One running goal. Move-only; destroying it (or Close()) discards the rest.
class Query {
 public:
  Query(Query&&) noexcept;
  Query& operator=(Query&&) noexcept;
  ~Query();

  // Finds the next solution: true if there is one, false when there are no
  // more. A goal that raises gives a non-OK status whose message is the
  // printed error (kResourceExhausted for resource errors, kDeadlineExceeded
  // for time, kCancelled for cancel, kInvalidArgument otherwise); exception()
  // then holds the ball. After false or an error, Next() returns false.
  Result<bool> Next();

  // The goal's named variables (not _ and _Name ones), in order of appearance.
  const std::vector<std::string>& variable_names() const;
  // Value of variable i / of a name in the current solution (valid until Next()).
  TermRef value(size_t i) const;
  TermRef value(std::string_view name) const;
  // The uncaught ball after Next() reported an error.
  TermRef exception() const;
  // "X = a, Y = f(_G1)" as the toplevel prints a solution ("true" when none).
  std::string BindingsText() const;
  // Number of inferences made so far by this query.
  uint64_t inferences() const;
  // The exit code if the goal called halt/0,1 (Next() then reports kCancelled).
  std::optional<int> halt_code() const;
  void Close();

  // Engine internals.
  internal::Machine* machine() const { return m_.get(); }

 private:
  friend class Engine;
  Query();
  std::unique_ptr<internal::Machine> m_;
  std::vector<std::string> names_;
  bool finished_ = false;
};

class Engine {
 public:
  // Creates an engine with the builtins, the bundled library and `options`.
  static Result<std::unique_ptr<Engine>> Create(const EngineOptions& options = {});
  ~Engine();

  // Consults Prolog text: clauses are added, directives run. Loading goes on
  // after an error; all problems are returned (and not fatal). The returned
  // Status is an error if any syntax error or failed directive was seen, with
  // every diagnostic in its message. `file` names the source in diagnostics.
  Status ConsultText(std::string_view text,
                     std::string_view file = "<text>",
                     std::vector<Diagnostic>* diagnostics = nullptr);
  // Consults a file (NotFound if it cannot be read).
  Status ConsultFile(const std::filesystem::path& path,
                     std::vector<Diagnostic>* diagnostics = nullptr);

  // Registers a foreign predicate (before queries run). Replaces user clauses
  // of the same name/arity. Also see RegisterAll.
  void RegisterDet(std::string_view name, uint32_t arity, DetFn fn);
  void RegisterNondet(std::string_view name, uint32_t arity, NondetFn fn);
  void RegisterAll(const BuiltinRegistry& registry);

  // Starts a goal given as text ("member(X, [1,2])", no final '.' needed).
  // InvalidArgument on a syntax error. The goal runs on the first Next().
  Result<Query> StartQuery(std::string_view goal, QueryOptions options = {});
  // Starts a goal given as a term; its variables (in depth-first order) are
  // named _0, _1, ... in Query::variable_names().
  Result<Query> StartQuery(const OwnedTerm& goal, QueryOptions options = {});

  // Runs goal once: true if it succeeded, false if it failed, error if it raised.
  Result<bool> RunOnce(std::string_view goal, QueryOptions options = {});

  // A person-readable account of an uncaught error ball, as SWI-Prolog
  // prints it: "Unknown procedure: foo/0", "Arithmetic: evaluation error: zero_divisor".
  static std::string DescribeError(TermRef ball);

  // Engine internals.
  internal::Program* program() const { return program_.get(); }

 private:
  Engine();
  std::unique_ptr<internal::Program> program_;
};

}  // namespace somkb::engine
