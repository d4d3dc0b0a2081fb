// SPDX-License-Identifier: BSD-3-Clause
//
// KnowledgeBase: the SOM+ knowledge base as clients see it -- a TripleStore
// (T-box, assertions, timed perceptions) plus a rule engine with the RDF/OWL,
// perception, spatial, unit and map predicates registered, the ontology
// (ontology/*.ttl, compiled into the binary) loaded on first creation, the
// rules of kb/*.pl (compiled in) and the rule sources persisted in the store
// consulted at open. The server and the command line use only this class.
//
// Thread safety
// -------------
// Ask() may be called from many threads at once: each query runs on its own
// engine state over a consistent store snapshot taken when it starts, and
// never sees a later tell. Tell/TellClauses/Forget/Perceive/Load are
// serialized; each is one durable store transaction when it returns OK (for a
// file-backed KB), and queries started after it returns see it.
//
// Errors (Status codes, as the server maps them to reply codes):
//  kInvalidArgument     syntax error in a goal or clause text (the message
//                       names line/column), bad triple, bad pose
//  kFailedPrecondition  the goal raised an uncaught Prolog error (message has
//                       the error term, e.g. "existence_error(procedure,foo/1)")
//  kDeadlineExceeded    the query ran past AskOptions::timeout
//  kResourceExhausted   inference, memory or depth limit reached
//  kCancelled           AskOptions::cancel was set
//  kIOError/kCorruption store failures (file not writable, not a somkb db)
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/geometry/oriented_box.h"
#include "somkb/som/writer.h"
#include "somkb/store/rdf_io.h"
#include "somkb/store/term.h"
#include "somkb/store/triple_store.h"

namespace somkb::reason {

// A term of an answer, detached from the engine (it owns its data), so that
// callers can keep, print or serialise it after the query ends.
struct Value {
  // kTerm: a term given only as its writeq text because it is nested deeper
  // than kMaxDepth. (A cyclic binding, X = f(X), arrives as SWI-Prolog's
  // finite @(Template, [S_1=Value, ...]) compound.)
  enum class Kind { kAtom, kInteger, kFloat, kString, kVariable, kList, kCompound, kTerm };
  // 1,000 levels keep the recursive detach (and Value's own destructor and
  // printers) well inside a thread's stack, also under AddressSanitizer.
  static constexpr int kMaxDepth = 1'000;
  Kind kind = Kind::kAtom;
  // kAtom: the atom text (an RDF resource is an atom holding its full IRI);
  // kString, kTerm: the text; kCompound: the functor name; kVariable: "_G123".
  std::string text;
  std::int64_t integer = 0;  // kInteger
  double real = 0;           // kFloat
  std::vector<Value> args;   // kList: the elements; kCompound: the arguments

  // writeq form, as swipl's top level prints it ('http://...#Cup67', [a, b], f(1, x)).
  std::string ToText() const;
  // JSON: atoms and strings as strings (IRIs as full IRI strings), numbers as
  // numbers, lists as arrays, variables as {"var":"_G1"}, other compound terms
  // as {"functor":"f","args":[...]}, kTerm as {"term":"f(f(..."}.
  std::string ToJson() const;
};

// One variable binding of a solution: the variable's name in the goal text.
struct Binding {
  std::string name;
  Value value;
};

// One solution: the bindings of the goal's named variables (not `_`-prefixed
// ones), in order of first appearance in the goal.
struct Solution {
  std::vector<Binding> bindings;
  // "X = a,\nY = b" as swipl's top level shows it ("true" when no bindings).
  std::string ToText() const;
  // {"X":...,"Y":...} on one line.
  std::string ToJson() const;
};

// Limits and context of one query.
struct AskOptions {
  std::size_t limit = 0;                                  // max solutions; 0 = all
  std::chrono::milliseconds timeout{10'000};              // wall time of the whole query
  std::uint64_t max_inferences = 500'000'000;             // resource_error(inferences) past this
  std::size_t max_memory_bytes = std::size_t{512} << 20;  // term/trail/stack budget
  // The time holds/1 (and rdf_triple on computable properties) evaluates at,
  // in seconds since the epoch; unset = now. holds/2 takes its own time.
  std::optional<double> time;
  // Geometry of the spatial relations (see geometry/relations.h); exact boxes by default.
  geometry::Semantics semantics = geometry::Semantics::kOriented;
  // Set to true from another thread to stop the query (kCancelled).
  const std::atomic<bool>* cancel = nullptr;
  // Receives what the goal prints (write/1, format/2 ...); unset = discarded.
  std::function<void(std::string_view)> output;
  // The ask changes no rule program or setting that other asks see:
  // assert/retract, op/3, set_prolog_flag/2, consult/1, rdf_register_prefix/2
  // ... raise permission_error(modify, program, Name/Arity); nb_setval/2 is
  // private to it (engine::QueryOptions::isolated). KB writes are not
  // affected: they are durable tells (see read_only).
  bool isolated = true;
  // A read-only client (a read-only server, the web page unless it allows
  // tells): rdf_assert/3,4, rdf_retractall/3,4 and perceive/3 raise
  // permission_error(modify, knowledge_base, Name/Arity), extension records fail. Otherwise
  // each is one durable store transaction, serialised with the tells, done
  // when the call succeeds (a failed commit raises resource_error).
  bool read_only = false;
  // Whether the ask may read and write files (rdf_load/1,2, rdf_save/1,2).
  // Without it they raise permission_error(access, source_sink, File): a
  // server turns it on only with serve --allow-file-access.
  bool file_access = true;
};

// The solutions of a running query, pulled one at a time. Owns the query's
// engine state and its store snapshot; destroy it to abandon the query.
class Answers {
 public:
  virtual ~Answers() = default;
  // Next solution into *out: true, or false when there are no more (or the
  // limit is reached). An error (timeout, resource, Prolog error) ends it.
  virtual Result<bool> Next(Solution* out) = 0;
  // Names of the goal's variables, in order of first appearance.
  virtual const std::vector<std::string>& variables() const = 0;
};

// A triple to tell, as RDF terms.
struct Triple {
  store::Term s, p, o;
};

// What Load() did.
struct LoadSummary {
  std::string kind;         // "rdf" or "rules"
  store::LoadReport rdf;    // for RDF files
  std::size_t clauses = 0;  // for rule files: clauses consulted
};

// Figures for `somkb stats` and the server's stats op.
struct KbStats {
  store::StoreStats store;
  std::size_t rule_sources = 0;  // persisted rule files
  std::size_t perceptions = 0;   // timed perceptions known to the timeline
  std::size_t perceived_objects = 0;
};

// How a KnowledgeBase is opened.
struct KbOptions {
  // Load the bundled ontology (T-box, units, computable declarations) into
  // graph T when the store has none yet (first creation).
  bool load_ontology = true;
  // Consult the bundled kb/*.pl rules and the rule sources stored in the KB.
  bool consult_rules = true;
  store::StoreOptions store;
};

class KnowledgeBase {
 public:
  // Opens (creating when missing) a durable KB backed by a SQLite file.
  static Result<std::unique_ptr<KnowledgeBase>> Open(const std::filesystem::path& path,
                                                     const KbOptions& options = {});
  // A memory-only KB (tests, scratch).
  static Result<std::unique_ptr<KnowledgeBase>> OpenMemory(const KbOptions& options = {});
  virtual ~KnowledgeBase() = default;

  // Starts a query; goal is Prolog text with or without the final '.'
  // (e.g. "rdf_has(knowrob:'Cup67', rdf:type, C)"). A syntax error is
  // reported here, with the column in the goal.
  virtual Result<std::unique_ptr<Answers>> Ask(std::string_view goal,
                                               const AskOptions& options = {}) const = 0;
  // Convenience: all solutions (up to options.limit) at once.
  Result<std::vector<Solution>> AskAll(std::string_view goal, const AskOptions& options = {}) const;

  // Adds triples to `graph` (an IRI; default: the assertion graph A).
  virtual Status Tell(const std::vector<Triple>& triples, std::string_view graph = {}) = 0;
  // Applies what a som::Writer produced (removals, then additions, each in its
  // graph A or S) as one durable transaction. Prefer Record(), which builds
  // the Writer over the KB's state under the write lock.
  virtual Status Tell(const som::Changes& changes) = 0;
  // Runs `write` with a som::Writer over the KB's current state and applies
  // what it wrote as one durable transaction, serialized with every other
  // write, so fresh IRIs and detection chains stay right under concurrent
  // writers. An error returned by `write` is returned and nothing changes.
  virtual Status Record(const std::function<Status(som::Writer&)>& write) = 0;
  // Parses RDF text (Turtle or N-Triples) and adds it to `graph`.
  virtual Status TellRdf(std::string_view text, std::string_view graph = {}) = 0;
  // Consults Prolog clauses and persists them as the rule source `name`
  // (replacing an earlier source of that name). Nothing changes on a syntax
  // error; a directive that raises an error is reported and nothing is persisted.
  virtual Status TellClauses(std::string_view text, std::string_view name = "told.pl") = 0;
  // Consults Prolog clauses into this open KB only (not persisted), e.g.
  // `somkb query -c rules.pl`. Nothing changes on a syntax error.
  virtual Status Consult(std::string_view text, std::string_view name) = 0;
  // Removes every triple matching the pattern (unset = any) in `graph` (empty = all graphs).
  // Returns the number removed.
  virtual Result<std::uint64_t> Forget(const std::optional<store::Term>& s,
                                       const std::optional<store::Term>& p,
                                       const std::optional<store::Term>& o,
                                       std::string_view graph = {}) = 0;
  // Records that `object` (an IRI) was perceived at `pose` (row-major 4x4) at
  // `time` (seconds), as perceive/3 does: a SemanticMapPerception with
  // objectActedOn, eventOccursAt, startTime, latest/previousDetectionOfObject.
  // Returns the perception's IRI.
  virtual Result<std::string> Perceive(std::string_view object,
                                       const std::array<double, 16>& pose,
                                       double time) = 0;
  // Loads a file: .pl as rules (checked, consulted, persisted), anything else as RDF.
  virtual Result<LoadSummary> Load(const std::filesystem::path& path,
                                   std::string_view graph = {}) = 0;
  virtual KbStats Stats() const = 0;
  // prefix:Local expanded with the prefix table the rules use (rdf, rdfs, owl,
  // xsd, knowrob, qudt, unit, ... and rdf_register_prefix/2's), so that a
  // tell stores what an ask of the same text finds; other text unchanged.
  virtual std::string ExpandIri(std::string_view text) const = 0;

  // The underlying store (for export and statistics); do not write to it directly.
  virtual store::TripleStore& store() = 0;
};

// Checks Prolog clause text for syntax errors without consulting it
// anywhere: OK, or InvalidArgument listing "name:line:column: ..." per error.
Status CheckRuleSyntax(std::string_view text, std::string_view name);

}  // namespace somkb::reason
