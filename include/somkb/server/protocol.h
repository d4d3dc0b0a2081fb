// SPDX-License-Identifier: BSD-3-Clause
//
// The tell/ask wire protocol of `somkb serve`: a pure codec (no I/O) between
// request/reply lines and typed values. The server, the clients and the
// tests share it, so the protocol is defined in exactly one place.
//
// Protocol (version 1)
// --------------------
// Transport: a Unix-domain stream socket (never TCP). Every request is one
// line of JSON (UTF-8, terminated by '\n'; a trailing '\r' is ignored, empty
// lines are ignored). Every request object carries an "id" (an integer or a
// string) that is echoed in every reply line for it. A connection handles its
// requests in the order they arrive; use several connections for parallel
// asks. Each request ends with exactly one terminal line: either
//   {"id":ID,"done":true,...}             success
//   {"id":ID,"error":{"code":C,"message":M}}   failure (after any solutions sent)
//
// Requests:
//   {"id":1,"op":"ask","query":"GOAL","limit":N,"timeout_ms":T,"time":S,"format":"json"}
//       GOAL is Prolog text; the final '.' is optional. limit (>= 0, 0 = no
//       limit, the default), timeout_ms (> 0; default and ceiling set by the
//       server), time (seconds since the epoch: the reference time for
//       time-dependent predicates such as holds/2; default now), format
//       ("json", the default, or "text": bindings as Prolog text as written
//       by `somkb query`) are optional. One line per solution as found:
//         {"id":1,"solution":{"B":"http://knowrob.org/kb/knowrob.owl#Drawer1","N":3}}
//       binding every named variable of the goal (not those starting with
//       '_'), keys in the order the variables first appear in the goal, then
//       {"id":1,"done":true,"count":n}. With "format":"text" each value is
//       its Prolog text (writeq, e.g. "'http://...#Cup67'") and unbound
//       variables are left out, as swipl's top level shows them. Solutions
//       are sent while the search goes on; an error after some solutions
//       ends the ask with an error line instead of the done line.
//       Asks are isolated: an ask cannot change the rules or settings other
//       clients see (assert/retract, op/3, set_prolog_flag/2, consult/1,
//       rdf_register_prefix/2 raise permission_error(modify, program, PI);
//       nb_setval/2 is private to the ask). Its KB writes (rdf_assert/3,4,
//       rdf_retractall/3,4, perceive/3) are durable, serialised store
//       transactions like a tell, done when the call succeeds; with
//       "read_only":true (or on a server started with --read-only) they raise
//       permission_error(modify, knowledge_base, PI) instead.
//   {"id":2,"op":"tell","triples":[[S,P,O],...],"graph":"A"}
//   {"id":3,"op":"tell","clauses":"fact(a). rule(X) :- fact(X).","name":"told.pl"}
//       Triples: S and P are IRIs; O is an IRI (a JSON string), a number
//       (xsd:integer or xsd:double), a boolean (xsd:boolean) or a literal
//       object {"literal":"text","type":IRI} / {"literal":"text","lang":"en"}.
//       IRIs may be prefixed (knowrob:Cup67, unit:Centimeter) with the KB's
//       prefix table, the one asks use (rdf, rdfs, owl, xsd, knowrob, qudt,
//       unit, computable, comp_spatial, somkb). graph defaults to "A". Acknowledged with
//       {"id":2,"done":true,"count":n} only once the change is durable.
//   {"id":4,"op":"forget","triples":[[S,P,O],...],"graph":G}
//       Removes matching triples; null in any position matches anything;
//       graph is optional (all graphs). {"id":4,"done":true,"count":removed}.
//   {"id":5,"op":"perceive","object":IRI,"pose":[16 numbers],"time":S}
//       Records a reified, timed perception of the object (row-major 4x4
//       pose in metres; time in seconds since the epoch, default now).
//       Done line: {"id":5,"done":true,"count":1,"perception":IRI}.
//   {"id":6,"op":"load","path":"/abs/file.ttl","graph":"A"}   (a file the server can read:
//       .ttl/.nt/.owl/.rdf as RDF into "graph" (default "A"), .pl as rules).
//       Done line: count = triples added (or clauses), plus "kind", "read", "skipped".
//   {"id":7,"op":"stats"}  -> {"id":7,"done":true,"stats":{...}}
//   {"id":0,"op":"hello","read_only":true}
//       Declares this connection read-only for the rest of its life: every
//       later tell, forget, perceive, load and import on it is refused with
//       read_only, and its asks run as "read_only":true (their rdf_assert,
//       rdf_retractall and perceive raise permission_error(modify,
//       knowledge_base, PI)); other connections still write. A robot's
//       viewers, planners and dashboards send it first, so that a bug in
//       them cannot change the map that perception writes. It cannot be
//       undone on that connection ("read_only":false afterwards: read_only
//       error); reconnect to write. Any request may come before it.
//       Done line: {"id":0,"done":true,"protocol":1,"read_only":true}.
//   {"id":8,"op":"import","capture":"/abs/capture","out":"/abs/out","name":"kitchen"}
//       Runs `somkb import` in the server process on a capture folder the
//       server can read (out and name optional, as the command's --out and
//       --name) and records it into the served KB in one durable transaction,
//       with the same code as `somkb --kb DB import`. Other writes wait while
//       it runs; asks do not. Done line: count = camera perceptions recorded,
//       plus "capture", "camera", "map" (IRIs) and "views". A server built
//       without the mapping pipeline answers bad_field.
//
// Values in solutions ("format":"json"):
//   IRIs and atoms            -> JSON strings (IRIs always in full)
//   integers and floats       -> JSON numbers (inf/nan as the strings "inf"/"nan")
//   Prolog strings            -> JSON strings
//   proper lists              -> JSON arrays
//   literal(type(T,V))        -> {"literal":V,"type":T};  literal(V) -> {"literal":V}
//   unbound variables         -> {"var":"_G12"}
//   other compound terms      -> {"functor":"f","args":[...]}
//   cyclic terms (X = f(X))   -> SWI's finite form @(S_1,[S_1=f(S_1)]) as a compound
//   the part of a term nested over 1,000 deep -> {"term":"f(f(..."} (its writeq text)
// (`somkb ask --format json` prints literals as compounds, like `somkb query`.)
//
// Limits (server options, see server.h; `somkb serve` flags): a request line
// is at most 16 MiB (--max-line-bytes); an ask's timeout_ms defaults to 10 s
// (--timeout) and is capped at 600 s (--max-timeout); each ask has a memory
// budget (--max-memory-mb, default the KB's 512 MiB) and the KB's inference
// budget, past which it fails with "resource"; at most 256 unstarted requests are buffered
// per connection (reading pauses beyond) and 1 MiB of unsent replies (the
// ask pauses until the client reads; a client that reads nothing for 30 s
// is disconnected). Tells, forgets, perceives and loads run one at a time;
// asks run in parallel, each on a snapshot taken when it starts, so an ask
// sees a tell completely or not at all.
//
// Security: the socket file is created mode 0600; the server refuses to
// start in a world-writable directory unless it is sticky (/tmp), refuses
// peers whose uid (SO_PEERCRED) differs from its own unless started with
// --allow-other-users, and never listens on TCP. A stale socket file left by
// a crashed server is replaced; a live server's socket or a non-socket file
// at the path is not (start fails with what to do). SIGTERM/SIGINT finish
// in-flight requests, then remove the socket file.
//
// Error codes (stable; clients may switch on them):
//   bad_json        the line is not a JSON object: fix the request encoding
//   unknown_op      "op" is not one of the ops above
//   bad_field       a field is missing or has the wrong type (message names it)
//   too_large       the line exceeds the server's limit; the connection is closed
//   syntax_error    the goal or clause text does not parse (message has the position)
//   exception       the goal raised an uncaught Prolog error
//   timeout         the ask ran past its timeout_ms; its worker is freed
//   resource        the ask exceeded its memory/inference/depth limit
//   not_found       a file or object named by the request does not exist
//   io_error        the knowledge base could not read or write its file
//   permission_denied  the peer's uid is not allowed (connection closed)
//   busy            the server is at its connection limit; retry later
//   shutting_down   the server is stopping; reconnect after restart
//   cancelled       the ask was cancelled (its client went away, or the server stopped)
//   internal        a bug: please report it with the request
//   read_only       a write to a read-only server (serve --read-only) or on a connection
//                   that sent hello with "read_only":true: use a writable connection
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"

namespace somkb::server {

// The stable error codes of the protocol (see the header comment).
enum class ErrorCode {
  kBadJson,
  kUnknownOp,
  kBadField,
  kTooLarge,
  kSyntaxError,
  kException,
  kTimeout,
  kResource,
  kNotFound,
  kIoError,
  kPermissionDenied,
  kBusy,
  kShuttingDown,
  kCancelled,
  kInternal,
  kReadOnly,
};

// The wire name of a code ("bad_json").
std::string_view ErrorCodeName(ErrorCode code);

// The code for a wire name; kInternal for names this version does not know.
ErrorCode ErrorCodeFromName(std::string_view name);

// The wire code for a backend Status. `for_ask` maps invalid_argument to
// syntax_error (a goal that does not parse) rather than bad_field.
ErrorCode ErrorCodeFromStatus(const Status& status, bool for_ask);

// The Status a client reports for an error reply (code mapped back).
Status StatusFromError(ErrorCode code, const std::string& message);

// A request's id: an integer or a string, kept as JSON to echo it verbatim.
using RequestId = nlohmann::json;

// One RDF node of a tell/forget triple.
struct RdfNode {
  enum class Kind { kIri, kLiteral, kAny };
  Kind kind = Kind::kIri;
  std::string text;      // the IRI (prefixes left as written) or the lexical form
  std::string datatype;  // literal datatype IRI; empty for plain/lang literals
  std::string lang;      // literal language tag
};

// One triple of a tell/forget request.
struct RdfTriple {
  RdfNode subject, predicate, object;
};

// {"op":"ask",...}
struct AskRequest {
  std::string query;
  uint64_t limit = 0;                  // 0: all solutions
  std::optional<uint32_t> timeout_ms;  // unset: the server's default
  std::optional<double> time;          // reference time, seconds since epoch
  bool text_format = false;            // "format":"text"
  // "read_only":true: the ask may not write the KB (rdf_assert, rdf_retractall
  // and perceive raise permission_error(modify, knowledge_base, _)).
  bool read_only = false;
};

// {"op":"tell",...}: either triples or clauses.
struct TellRequest {
  std::vector<RdfTriple> triples;
  std::string graph = "A";
  std::optional<std::string> clauses;
  std::string name = "told.pl";  // rule source name for clauses
};

// {"op":"forget",...}
struct ForgetRequest {
  std::vector<RdfTriple> patterns;
  std::optional<std::string> graph;  // unset: every graph
};

// {"op":"perceive",...}
struct PerceiveRequest {
  std::string object;
  std::array<double, 16> pose{};  // row-major 4x4
  std::optional<double> time;
};

// {"op":"load",...}
struct LoadRequest {
  std::string path;
  std::string graph;  // empty: "A"
};

// {"op":"stats"}
struct StatsRequest {};

// {"op":"hello",...}: what the connection declares about itself.
struct HelloRequest {
  bool read_only = false;  // refuse this connection's writes from now on
};

// {"op":"import",...}
struct ImportRequest {
  std::string capture;  // capture folder, as the server sees it
  std::string out;      // empty: write no files
  std::string name;     // empty: the folder's name
};

using RequestBody = std::variant<AskRequest,
                                 TellRequest,
                                 ForgetRequest,
                                 PerceiveRequest,
                                 LoadRequest,
                                 StatsRequest,
                                 ImportRequest,
                                 HelloRequest>;

// A decoded, validated request.
struct Request {
  RequestId id;
  RequestBody body;
  // True for the ops that change the knowledge base (run serialized).
  bool IsWrite() const;
};

// A request that could not be decoded: the reply to send for it.
struct DecodeError {
  RequestId id;  // null when the line had no usable id
  ErrorCode code;
  std::string message;
};

// Decodes one request line (without its '\n'). Never throws.
std::variant<Request, DecodeError> DecodeRequest(std::string_view line);

// One solution: each named variable with its value, in order of appearance.
using Bindings = std::vector<std::pair<std::string, nlohmann::json>>;

// Reply lines, each ending in '\n'. They are appended to `out` so a writer
// can batch them without copies.
void AppendSolution(const RequestId& id, const Bindings& bindings, std::string* out);
// The same line in parts, for a solution object written in place
// (AskCursor::NextJson): AppendSolutionStart, the object, AppendSolutionEnd.
void AppendSolutionStart(const RequestId& id, std::string* out);
void AppendSolutionEnd(std::string* out);
// {"X":...,"Y":...}: the bindings object of a solution line.
void AppendBindings(const Bindings& bindings, std::string* out);
// A string as JSON (as nlohmann's dump(): UTF-8 kept, invalid bytes as U+FFFD).
void AppendJsonString(std::string_view text, std::string* out);
void AppendDone(const RequestId& id, uint64_t count, std::string* out);
void AppendDoneWith(const RequestId& id,
                    std::string_view key,
                    const nlohmann::json& value,
                    std::string* out);
// {"id":ID,"done":true, ...fields} (fields: a JSON object).
void AppendDoneFields(const RequestId& id, const nlohmann::json& fields, std::string* out);
void AppendError(const RequestId& id, ErrorCode code, std::string_view message, std::string* out);

// Request lines (with '\n'), for clients.
std::string EncodeAsk(const RequestId& id, const AskRequest& ask);
std::string EncodeTell(const RequestId& id, const TellRequest& tell);

// Converts a triple to its wire form [s, p, o].
nlohmann::json EncodeTriple(const RdfTriple& triple);

// Parses one wire triple [s, p, o] (`allow_any`: null matches anything).
// `where` names the field in error messages ("triples[3]").
Result<RdfTriple> DecodeTriple(const nlohmann::json& value,
                               bool allow_any,
                               const std::string& where);

}  // namespace somkb::server
