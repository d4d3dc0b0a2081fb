// SPDX-License-Identifier: BSD-3-Clause
//
// somkb --kb FILE.db serve --socket PATH      the tell/ask server
// somkb --kb FILE.db serve --http 127.0.0.1:PORT   the map page and its HTTP API
//       (alone or beside --socket; see somkb/server/http_server.h)
// somkb ask --socket PATH 'GOAL' [--format text|json] [--limit N] [--time T]
// somkb tell --socket PATH [--triple S P O]... [--graph G] [--clauses TEXT]
//            [--file FILE.ttl|.nt|.owl|.rdf|.pl] [--load FILE]
// somkb --kb FILE.db repl | somkb repl --socket PATH   an interactive top level
// Output and exit codes of ask are those of `somkb query` (0 solution,
// 1 none, 2 error). The protocol is documented in somkb/server/protocol.h.
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/http_server.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/repl.h"
#include "somkb/server/server.h"
#include "somkb/store/rdf_io.h"
#include "somkb/store/write_batch.h"

namespace somkb::cli {
namespace {

using nlohmann::ordered_json;

bool ParseSeconds(const std::string& text, double* out) {
  std::string s = text;
  if (auto pos = s.rfind("timepoint_"); pos != std::string::npos) s = s.substr(pos + 10);
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*out);
}

using server::SolutionText;

// A wire value (protocol.h) in the JSON form of `somkb query --format json`:
// the wire writes literal(type(T,V)) as {"literal":V,"type":T} (the form a
// tell takes), `somkb query` as the plain compound; compounds keep
// "functor" before "args".
ordered_json QueryJson(const ordered_json& v) {
  if (v.is_array()) {
    ordered_json a = ordered_json::array();
    for (const auto& e : v) a.push_back(QueryJson(e));
    return a;
  }
  if (!v.is_object()) return v;
  auto compound = [](std::string name, ordered_json args) {
    ordered_json c = ordered_json::object();
    c["functor"] = std::move(name);
    c["args"] = std::move(args);
    return c;
  };
  if (v.contains("literal")) {
    ordered_json text = QueryJson(v["literal"]);
    if (v.contains("type"))
      return compound("literal", {compound("type", {QueryJson(v["type"]), std::move(text)})});
    if (v.contains("lang"))
      return compound("literal", {compound("lang", {QueryJson(v["lang"]), std::move(text)})});
    return compound("literal", {std::move(text)});
  }
  if (v.contains("functor") && v.contains("args"))
    return compound(v["functor"], QueryJson(v["args"]));
  return v;  // {"var":"_G1"}
}

Result<std::unique_ptr<reason::KnowledgeBase>> OpenKb(const CliContext& ctx) {
  if (ctx.kb_path.empty()) return reason::KnowledgeBase::OpenMemory();
  return reason::KnowledgeBase::Open(ctx.kb_path);
}

// ------------------------------------------------------------------ serve

struct ServeArgs {
  std::string socket;
  bool allow_other_users = false;
  size_t workers = 0;
  uint32_t slow_ask_ms = 5;     // ServerOptions::slow_ask_ms
  size_t slow_ask_workers = 0;  // ServerOptions::slow_ask_workers
  size_t max_line_bytes = 16u << 20;
  double timeout_s = 10;
  double max_timeout_s = 600;
  uint64_t max_memory_mib = 0;  // 0: the KB's default budget per ask
  std::string http;             // HOST:PORT of the map page; empty: none
  bool http_allow_remote = false;
  std::string http_token_file;
  bool http_allow_tell = false;
  bool read_only = false;
  bool allow_file_access = false;
};

// HOST:PORT, [V6]:PORT or PORT (loopback).
bool ParseHttpAddress(const std::string& text, std::string* host, int* port) {
  std::string h = "127.0.0.1", p = text;
  if (!text.empty() && text[0] == '[') {
    auto end = text.find("]:");
    if (end == std::string::npos) return false;
    h = text.substr(1, end - 1);
    p = text.substr(end + 2);
  } else if (auto colon = text.rfind(':'); colon != std::string::npos) {
    h = text.substr(0, colon);
    p = text.substr(colon + 1);
  }
  char* end = nullptr;
  long n = std::strtol(p.c_str(), &end, 10);
  if (h.empty() || p.empty() || *end != '\0' || n < 0 || n > 65535) return false;
  *host = h;
  *port = static_cast<int>(n);
  return true;
}

// Starts the HTTP server of `serve --http` (nullptr when not asked for).
Result<std::unique_ptr<server::HttpServer>> StartHttp(const CliContext& ctx,
                                                      const ServeArgs& a,
                                                      server::Backend* backend) {
  if (a.http.empty()) return std::unique_ptr<server::HttpServer>();
  server::HttpOptions h;
  if (!ParseHttpAddress(a.http, &h.host, &h.port))
    return InvalidArgumentError("--http '" + a.http +
                                "' is not HOST:PORT (e.g. 127.0.0.1:8080; port 0: any free one)");
  h.allow_remote = a.http_allow_remote;
  h.allow_tell = a.http_allow_tell;
  if (!a.http_token_file.empty()) {
    std::ifstream in(a.http_token_file);
    if (!in || !std::getline(in, h.token) || h.token.size() < 16)
      return InvalidArgumentError("--http-token-file " + a.http_token_file +
                                  ": cannot read a token of 16 or more characters from its first "
                                  "line");
    while (!h.token.empty() && std::isspace(static_cast<unsigned char>(h.token.back())))
      h.token.pop_back();
  }
  if (!ctx.kb_path.empty()) h.base_dir = std::filesystem::path(ctx.kb_path).parent_path().string();
  h.default_timeout_ms = static_cast<uint32_t>(std::max(1.0, a.timeout_s * 1000));
  h.max_timeout_ms = static_cast<uint32_t>(std::max(1.0, a.max_timeout_s * 1000));
  h.max_memory_bytes = a.max_memory_mib << 20;
  h.max_body_bytes = a.max_line_bytes;
  return server::HttpServer::Start(backend, h);
}

int RunServe(const CliContext& ctx, const ServeArgs& a) {
  if (ctx.kb_path.empty() && !ctx.quiet)
    std::fprintf(stderr,
                 "somkb: no --kb given: serving a memory-only KB (tells are lost on exit)\n");
  auto kb = OpenKb(ctx);
  if (!kb.ok()) return Fail(kb.status().message());
  server::KbBackend backend(kb->get());
#if SOMKB_HAVE_MAPPING
  backend.set_importer(MakeServerImporter());
#endif
  if (a.socket.empty() && a.http.empty())
    return Fail("serve needs --socket PATH, --http HOST:PORT or both");
  // Signals are taken by sigwait below when only HTTP is served; blocked
  // before any thread starts so that none of them gets one.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  if (a.socket.empty()) pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  auto http = StartHttp(ctx, a, &backend);
  if (!http.ok()) return Fail(http.status().message());
  if (*http) {
    // On stdout, flushed: scripts (tools/demo, the tests) read the URL from it.
    std::printf("map page: %s\n", (*http)->url().c_str());
    std::fflush(stdout);
  }
  if (a.socket.empty()) {
    if (!ctx.quiet)
      std::fprintf(stderr, "somkb: serving %s over HTTP; stop with Ctrl-C or SIGTERM\n",
                   ctx.kb_path.empty() ? "a memory KB" : ctx.kb_path.c_str());
    int sig = 0;
    sigwait(&stop_signals, &sig);
    (*http)->Stop();
    if (!ctx.quiet) std::fprintf(stderr, "somkb: stopped\n");
    return 0;
  }
  server::ServerOptions o;
  o.socket_path = a.socket;
  o.allow_other_uids = a.allow_other_users;
  o.workers = a.workers;
  o.slow_ask_ms = a.slow_ask_ms;
  o.slow_ask_workers = a.slow_ask_workers;
  o.max_line_bytes = a.max_line_bytes;
  o.default_timeout_ms = static_cast<uint32_t>(std::max(1.0, a.timeout_s * 1000));
  o.max_timeout_ms = static_cast<uint32_t>(std::max(1.0, a.max_timeout_s * 1000));
  o.max_memory_bytes = a.max_memory_mib << 20;
  o.read_only = a.read_only;
  o.allow_file_access = a.allow_file_access;
  auto server = server::Server::Start(&backend, o);
  if (!server.ok()) return Fail(server.status().message());
  server::Server::InstallSignalHandlers(server->get());
  if (!ctx.quiet)
    std::fprintf(stderr, "somkb: serving %s on %s; stop with Ctrl-C or SIGTERM\n",
                 ctx.kb_path.empty() ? "a memory KB" : ctx.kb_path.c_str(), a.socket.c_str());
  Status st = (*server)->Wait();
  server::Server::InstallSignalHandlers(nullptr);
  if (*http) (*http)->Stop();
  if (!st.ok()) return Fail(st.message());
  if (!ctx.quiet) std::fprintf(stderr, "somkb: stopped; %s removed\n", a.socket.c_str());
  return 0;
}

// ------------------------------------------------------------------ ask

struct AskArgs {
  std::string socket;
  std::string goal;
  std::string format = "text";
  uint64_t limit = 0;
  std::string time;
  double timeout_s = 60;
};

int RunAsk(const AskArgs& a) {
  auto client = server::Client::Connect(a.socket);
  if (!client.ok()) return Fail(client.status().message());
  server::AskRequest req;
  req.query = a.goal;
  req.limit = a.limit;
  req.timeout_ms = static_cast<uint32_t>(std::clamp(a.timeout_s * 1000, 1.0, 4e9));
  req.text_format = a.format == "text";
  if (!a.time.empty()) {
    double t = 0;
    if (!ParseSeconds(a.time, &t))
      return Fail("--time '" + a.time +
                  "' is not a time; give seconds since the epoch or timepoint_<seconds>");
    req.time = t;
  }
  Status st = (*client)->BeginAsk(req);
  if (!st.ok()) return Fail(st.message());
  ordered_json current, next;
  auto first = (*client)->NextSolution(&current);
  if (!first.ok()) return Fail(first.status().message());
  if (!*first) {
    if (req.text_format) std::cout << "false.\n";
    return 1;
  }
  for (;;) {
    auto more = (*client)->NextSolution(&next);
    if (req.text_format) {
      bool last = !more.ok() || !*more;
      std::cout << SolutionText(current) << (last ? ".\n" : " ;\n");
    } else {
      // The object keeps the goal's variable order, as `somkb query`.
      ordered_json sol = ordered_json::object();
      for (auto it = current.begin(); it != current.end(); ++it)
        sol[it.key()] = QueryJson(it.value());
      std::cout << sol.dump() << "\n";
    }
    std::cout.flush();
    if (!more.ok()) return Fail(more.status().message());
    if (!*more) return 0;
    std::swap(current, next);
  }
}

// ------------------------------------------------------------------ tell

struct TellArgs {
  std::string socket;
  std::vector<std::string> triples;  // flattened S P O S P O ...
  std::string graph = "A";
  std::string clauses;
  std::string file;
  std::string load;
};

// An object from the command line: "text" (quoted) or a number is a literal,
// anything else an IRI.
ordered_json ObjectArg(const std::string& o) {
  if (o.size() >= 2 && o.front() == '"' && o.back() == '"')
    return {{"literal", o.substr(1, o.size() - 2)}};
  char* end = nullptr;
  errno = 0;
  long long i = std::strtoll(o.c_str(), &end, 10);
  if (!o.empty() && *end == '\0' && errno == 0) return i;
  double d = std::strtod(o.c_str(), &end);
  if (!o.empty() && *end == '\0' && std::isfinite(d)) return d;
  return o;
}

// A parsed term as the protocol writes it: IRIs as strings, blank nodes as
// "_:label", literals as {"literal":..., "type"|"lang":...}.
nlohmann::json TermJson(const store::TermView& t) {
  if (t.is_iri()) return std::string(t.value);
  if (t.is_blank()) return "_:" + std::string(t.value);
  if (!t.language.empty())
    return {{"literal", std::string(t.value)}, {"lang", std::string(t.language)}};
  return {{"literal", std::string(t.value)}, {"type", std::string(t.datatype)}};
}

// Triples per tell request: well under the server's line limit (16 MB).
constexpr std::size_t kTriplesPerTell = 20'000;

// `tell --file` of an RDF file (by extension, as `load`): parsed here and sent
// as triples, in requests of kTriplesPerTell (each one durable transaction).
int TellRdfFile(const CliContext& ctx, server::Client& client, const TellArgs& a) {
  store::WriteBatch batch;
  store::LoadOptions lo;
  auto parsed = store::ParseRdfFile(a.file, lo, &batch);
  if (!parsed.ok()) return Fail(parsed.status().message() + " (nothing was sent)");
  auto term = [&](store::WriteBatch::Ref r) {
    return TermJson(batch.local_term(r & ~store::WriteBatch::kLocalBit));
  };
  std::uint64_t told = 0;
  nlohmann::json ts = nlohmann::json::array();
  auto flush = [&]() -> int {
    if (ts.empty()) return 0;
    nlohmann::json req = {{"op", "tell"}, {"triples", ts}, {"graph", a.graph}};
    auto reply = client.Call(req);
    if (!reply.ok()) {
      return Fail(reply.status().message() + " (" + std::to_string(told) + " triples of " + a.file +
                  " were told before this)");
    }
    told += (*reply)["count"].get<std::uint64_t>();
    ts = nlohmann::json::array();
    return 0;
  };
  for (const auto& op : batch.ops()) {
    if (!op.add) continue;
    ts.push_back({term(op.s), term(op.p), term(op.o)});
    if (ts.size() >= kTriplesPerTell && flush() != 0) return 2;
  }
  if (flush() != 0) return 2;
  if (!ctx.quiet) std::cout << "told: " << told << "\n";
  return 0;
}

int RunTell(const CliContext& ctx, const TellArgs& a) {
  int given = !a.triples.empty() + !a.clauses.empty() + !a.file.empty() + !a.load.empty();
  if (given != 1)
    return Fail(
        "tell needs exactly one of --triple S P O, --clauses TEXT, --file FILE, --load FILE");
  if (a.triples.size() % 3 != 0)
    return Fail("--triple takes three values: subject predicate object");
  auto client = server::Client::Connect(a.socket);
  if (!client.ok()) return Fail(client.status().message());
  nlohmann::json req;
  if (!a.triples.empty()) {
    nlohmann::json ts = nlohmann::json::array();
    for (size_t i = 0; i < a.triples.size(); i += 3)
      ts.push_back({a.triples[i], a.triples[i + 1], ObjectArg(a.triples[i + 2])});
    req = {{"op", "tell"}, {"triples", ts}, {"graph", a.graph}};
  } else if (!a.clauses.empty()) {
    req = {{"op", "tell"}, {"clauses", a.clauses}};
  } else if (!a.file.empty() && store::FormatFromPath(a.file) != store::RdfFormat::kAuto) {
    return TellRdfFile(ctx, **client, a);
  } else if (!a.file.empty()) {
    std::ifstream in(a.file, std::ios::binary);
    if (!in) return Fail("cannot read " + a.file + "; check the path given to --file");
    std::stringstream text;
    text << in.rdbuf();
    req = {{"op", "tell"},
           {"clauses", text.str()},
           {"name", std::filesystem::path(a.file).filename().string()}};
  } else {
    std::error_code ec;
    auto abs = std::filesystem::absolute(a.load, ec);
    req = {{"op", "load"}, {"path", ec ? a.load : abs.string()}, {"graph", a.graph}};
  }
  auto reply = (*client)->Call(req);
  if (!reply.ok()) return Fail(reply.status().message());
  if (!ctx.quiet) std::cout << "told: " << (*reply)["count"].dump() << "\n";
  return 0;
}

}  // namespace

void RegisterServerCommands(CLI::App& app, CliContext& ctx) {
  {
    auto a = std::make_shared<ServeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "serve",
        "Serve the KB (--kb) to tell/ask clients on a Unix socket and/or its map "
        "page over HTTP");
    cmd->add_option("--socket", a->socket,
                    "Socket path (its directory must not be world-writable unless sticky)");
    cmd->add_option("--http", a->http,
                    "Serve the map page and its HTTP API on HOST:PORT (loopback, e.g. "
                    "127.0.0.1:8080; port 0: any free one, printed)");
    cmd->add_flag("--http-allow-remote", a->http_allow_remote,
                  "Allow --http on a non-loopback address (a token is then required)");
    cmd->add_option("--http-token-file", a->http_token_file,
                    "Require the token on this file's first line from HTTP clients (default: "
                    "none on loopback, a random one printed in the URL otherwise)");
    cmd->add_flag("--http-allow-tell", a->http_allow_tell,
                  "Accept tells over HTTP and asks that change the KB (read-only by default)");
    cmd->add_flag("--allow-other-users", a->allow_other_users,
                  "Accept clients running as other uids");
    cmd->add_flag("--read-only", a->read_only,
                  "Refuse tells, forgets, perceives, loads and imports; asks may not write the KB");
    cmd->add_flag("--allow-file-access", a->allow_file_access,
                  "Let asks read and write files on this machine (rdf_load/1,2, rdf_save/1,2)");
    cmd->add_option("--workers", a->workers, "Ask worker threads (default: number of cores)");
    cmd->add_option("--slow-ask-ms", a->slow_ask_ms,
                    "An ask whose query used more CPU than this last time waits for a slow slot, "
                    "so quick asks keep a free worker (default 5; 0: no slow lane)");
    cmd->add_option("--slow-ask-workers", a->slow_ask_workers,
                    "Slow asks that may run at once (default 0: all workers but one)");
    cmd->add_option("--max-line-bytes", a->max_line_bytes, "Longest request line (default 16 MiB)");
    cmd->add_option("--timeout", a->timeout_s, "Default ask time limit in seconds (default 10)");
    cmd->add_option("--max-timeout", a->max_timeout_s,
                    "Ceiling for an ask's timeout_ms, in seconds (default 600)");
    cmd->add_option("--max-memory-mb", a->max_memory_mib,
                    "Memory budget of one ask in MiB; past it the ask fails with code resource "
                    "(default: the KB's, 512)")
        ->check(CLI::Range(uint64_t{1}, uint64_t{1} << 20));
    cmd->callback([&ctx, a] { ctx.run = [&ctx, a] { return RunServe(ctx, *a); }; });
  }
  {
    auto a = std::make_shared<AskArgs>();
    CLI::App* cmd =
        app.add_subcommand("ask", "Ask a running server a goal (output as `somkb query`)");
    cmd->add_option("--socket", a->socket, "The server's socket")->required();
    cmd->add_option("goal", a->goal, "The goal, as Prolog text (final '.' optional)")->required();
    cmd->add_option("--format", a->format, "Output format")->check(CLI::IsMember({"text", "json"}));
    cmd->add_option("--limit", a->limit, "At most N solutions (0: all)");
    cmd->add_option("--time", a->time, "Reference time (seconds or timepoint_<seconds>)");
    cmd->add_option("--timeout", a->timeout_s,
                    "Time limit in seconds (default 60; the server caps it)");
    cmd->callback([&ctx, a] { ctx.run = [a] { return RunAsk(*a); }; });
  }
  {
    auto a = std::make_shared<TellArgs>();
    CLI::App* cmd = app.add_subcommand("tell", "Tell a running server triples, clauses or a file");
    cmd->add_option("--socket", a->socket, "The server's socket")->required();
    cmd->add_option("--triple", a->triples,
                    "S P O (repeatable); IRIs may be prefixed (knowrob:Cup67); O as \"text\" or a "
                    "number is a literal")
        ->expected(3)
        ->allow_extra_args(false);
    cmd->add_option("--graph", a->graph, "Graph: A (default), T, S or an IRI");
    cmd->add_option("--clauses", a->clauses,
                    "Prolog clauses to add (persisted as rule source told.pl)");
    cmd->add_option("--file", a->file,
                    "A file to send: RDF (.ttl/.nt/.owl/.rdf) as triples into --graph, else "
                    "Prolog rules to persist");
    cmd->add_option("--load", a->load, "An RDF/.pl file the server reads itself");
    cmd->callback([&ctx, a] { ctx.run = [&ctx, a] { return RunTell(ctx, *a); }; });
  }
  {
    auto socket = std::make_shared<std::string>();
    CLI::App* cmd =
        app.add_subcommand("repl", "Interactive top level on the KB (--kb) or a server (--socket)");
    cmd->add_option("--socket", *socket, "Talk to this server instead of opening --kb");
    cmd->callback([&ctx, socket] {
      ctx.run = [&ctx, socket] {
        server::ReplOptions o;
        o.quiet = ctx.quiet;
        if (!socket->empty()) {
          server::RemoteReplSession s(*socket);
          return server::RunRepl(s, o);
        }
        auto kb = OpenKb(ctx);
        if (!kb.ok()) return Fail(kb.status().message());
        server::LocalReplSession s(kb->get());
        return server::RunRepl(s, o);
      };
    });
  }
}

}  // namespace somkb::cli
