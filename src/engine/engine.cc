// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/engine/engine.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "engine/atom_table.h"
#include "engine/builtins.h"
#include "engine/library_text.h"
#include "engine/machine.h"
#include "engine/modules.h"
#include "engine/program.h"
#include "engine/reader.h"
#include "engine/term_copy.h"
#include "engine/writer.h"

namespace somkb::engine {

using internal::Cell;
using internal::Machine;

std::string Diagnostic::ToString() const {
  std::string s = location.file + ":" + std::to_string(location.line) + ":" +
                  std::to_string(location.column) + ": " +
                  (severity == Severity::kError ? "error" : "warning") + ": " + message;
  return s;
}

// --- Query -------------------------------------------------------------------------

Query::Query() = default;
Query::Query(Query&&) noexcept = default;
Query& Query::operator=(Query&&) noexcept = default;
Query::~Query() = default;

Result<bool> Query::Next() {
  if (!m_ || finished_) return false;
  Machine::RunResult r = m_->Run();
  if (r == Machine::RunResult::kTrue) return true;
  finished_ = true;
  if (r == Machine::RunResult::kFalse) return false;
  if (m_->halted())
    return Status(StatusCode::kCancelled, "halt(" + std::to_string(m_->halt_code()) + ") called");
  TermRef ball = exception();
  std::string text = ball.ToString();
  StatusCode code = StatusCode::kInvalidArgument;
  if (ball.IsCompound() && ball.Name() == "error" && ball.Arity() == 2) {
    TermRef f = ball.Arg(0);
    if (f.IsCompound() && f.Name() == "resource_error" && f.Arity() == 1 && f.Arg(0).IsAtom()) {
      std::string_view what = f.Arg(0).AtomText();
      code = what == "time"        ? StatusCode::kDeadlineExceeded
             : what == "cancelled" ? StatusCode::kCancelled
                                   : StatusCode::kResourceExhausted;
    }
  }
  return Status(code, "goal raised " + text + ": " + Engine::DescribeError(ball));
}

const std::vector<std::string>& Query::variable_names() const { return names_; }

TermRef Query::value(size_t i) const {
  return TermRef(&m_->heap(), internal::MakeRef(m_->query_vars()[i]));
}

TermRef Query::value(std::string_view name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return value(i);
  }
  return TermRef();
}

TermRef Query::exception() const { return TermRef(&m_->ball_store(), m_->ball()); }

std::string Query::BindingsText() const {
  std::string out;
  WriteOptions o;
  std::unordered_map<uint64_t, std::string> names;
  for (size_t i = 0; i < names_.size(); ++i) {
    TermRef v = value(i);
    if (v.IsVar() && !names.count(v.cell().value)) names.emplace(v.cell().value, names_[i]);
  }
  for (size_t i = 0; i < names_.size(); ++i) {
    TermRef v = value(i);
    if (v.IsVar() && names[v.cell().value] == names_[i]) continue;
    if (!out.empty()) out += ", ";
    out += names_[i] + " = ";
    internal::WriteTerm(out, m_->heap(), v.cell(), o, m_->program()->ops(), 699, &names);
  }
  return out.empty() ? "true" : out;
}

uint64_t Query::inferences() const { return m_ ? m_->inferences() : 0; }

std::optional<int> Query::halt_code() const {
  if (m_ && m_->halted()) return m_->halt_code();
  return std::nullopt;
}

void Query::Close() {
  if (m_) m_->Close();
  finished_ = true;
}

// --- Engine ------------------------------------------------------------------------

namespace {

// Predicates that need the Engine (consult, use_module) or are accepted for
// SWI compatibility.
void RegisterEngineBuiltins(Engine* engine) {
  BuiltinRegistry r;
  // once: use_module/ensure_loaded semantics (a file is loaded the first time only).
  auto load = [engine](CallContext& c, bool once) -> bool {
    TermRef f = c.Arg(0);
    if (f.IsVar()) c.ThrowInstantiationError();
    std::vector<TermRef> files;
    if (f.IsListCell() || f.IsNil()) {
      for (TermRef t = f; t.IsListCell(); t = t.Arg(1)) files.push_back(t.Arg(0));
    } else {
      files.push_back(f);
    }
    for (TermRef file : files) {
      if (file.IsVar()) c.ThrowInstantiationError();
      if (file.IsCompound() && file.Name() == ":" && file.Arity() == 2) file = file.Arg(1);
      if (!file.IsAtom() && !file.IsString() && !(file.IsCompound() && file.Arity() == 1))
        c.ThrowTypeError("atom", file);
      internal::ResolvedSource src = internal::ResolveSource(engine, file);
      if (src.kind == internal::ResolvedSource::Kind::kBuiltin) continue;
      if (src.kind == internal::ResolvedSource::Kind::kMissing)
        c.ThrowExistenceError("source_sink", file);
      if (once) {
        internal::Program& prog = *engine->program();
        std::lock_guard<std::mutex> lock(prog.loaded_mu);
        if (!prog.loaded_once.insert(src.path).second) continue;
      }
      std::vector<Diagnostic> diags;
      // The file's directives run with the caller's context (its KB).
      const std::any* saved = internal::ConsultContext();
      internal::ConsultContext() = &c.user_context();
      Status st = engine->ConsultFile(src.path, &diags);
      internal::ConsultContext() = saved;
      for (const Diagnostic& d : diags) {
        std::cerr << (d.severity == Diagnostic::Severity::kError ? "ERROR: " : "Warning: ")
                  << d.location.file << ":" << d.location.line << ":" << d.location.column << ": "
                  << d.message << "\n";
      }
    }
    return true;
  };
  // Consulting changes the shared program: refused in an isolated query.
  auto refuse = [load](const char* name, int arity, bool once) {
    return [load, name, arity, once](CallContext& c) {
      if (c.machine()->options().isolated) {
        TermRef pi[2] = {c.MakeAtom(name), c.MakeInt(arity)};
        c.ThrowPermissionError("modify", "program", c.MakeCompound("/", pi));
      }
      return load(c, once);
    };
  };
  r.AddDet("consult", 1, refuse("consult", 1, false));
  r.AddDet("load_files", 2, refuse("load_files", 2, false));
  r.AddDet("ensure_loaded", 1, refuse("ensure_loaded", 1, true));
  r.AddDet("use_module", 1, refuse("use_module", 1, true));
  r.AddDet("use_module", 2, refuse("use_module", 2, true));
  r.AddDet("module", 2, [](CallContext&) { return true; });
  // '$unforeign'(Name/Arity): a declaration (dynamic, ...) of a consulted
  // file for an embedder's native takes its place, as a clause would.
  r.AddDet("$unforeign", 1, [engine](CallContext& c) {
    TermRef pi = c.Arg(0);
    if (pi.IsCompound() && pi.Arity() == 2 && (pi.Name() == "/" || pi.Name() == "//") &&
        pi.Arg(0).IsAtom() && pi.Arg(1).IsInt()) {
      uint32_t arity = static_cast<uint32_t>(pi.Arg(1).IntValue() + (pi.Name() == "//" ? 2 : 0));
      internal::Predicate* p =
          engine->program()->Find(internal::Intern(pi.Arg(0).AtomText()), arity);
      if (p != nullptr && !p->system.load() && p->control.load() == 0) p->foreign.store(false);
    }
    return true;
  });
  r.AddDet("set_stream", 2, [](CallContext&) { return true; });
  r.AddDet("style_check", 1, [](CallContext&) { return true; });
  engine->RegisterAll(r);
}

std::string PredIndicatorText(TermRef pi) { return pi.ToString(); }

// The consult diagnostic for a clause AddClause refused (`clause` in `store`).
std::string ClauseErrorText(const internal::ClauseError& e,
                            const internal::Store& store,
                            Cell clause) {
  using Kind = internal::ClauseError::Kind;
  switch (e.kind) {
    case Kind::kStaticProcedure: {
      std::string pi;
      internal::AppendAtom(pi, internal::Name(e.pred->name), true);
      return "No permission to modify static procedure `" + pi + "/" +
             std::to_string(e.pred->arity) + "'";
    }
    case Kind::kInstantiation:
      return "Arguments are not sufficiently instantiated (clause head is a variable)";
    case Kind::kCyclic:
      return "Cannot represent due to `cyclic_term' (a clause must be a finite term)";
    default:
      return "clause head or body is not callable: " + TermRef(&store, clause).ToString();
  }
}

}  // namespace

Engine::Engine() : program_(std::make_unique<internal::Program>()) {}
Engine::~Engine() = default;

Result<std::unique_ptr<Engine>> Engine::Create(const EngineOptions& options) {
  std::unique_ptr<Engine> engine(new Engine());
  internal::RegisterCoreBuiltins(*engine->program_);
  RegisterEngineBuiltins(engine.get());
  BuiltinRegistry lib;
  RegisterLibraryBuiltins(lib);
  engine->RegisterAll(lib);
  // Core predicates written in Prolog (consulted as library text, so user
  // files may redefine them).
  static const char* const kBoot = R"prolog(
with_output_to(Sink, Goal) :-
    '$begin_capture',
    (   catch(Goal, E, ('$end_capture'(_), throw(E)))
    ->  '$end_capture'(S), '$capture_result'(Sink, S)
    ;   '$end_capture'(_), fail
    ).
)prolog";
  {
    std::vector<Diagnostic> diags;
    Status st = engine->ConsultText(kBoot, "library/boot.pl", &diags);
    if (!st.ok()) return Status(StatusCode::kInternal, "engine boot text: " + st.message());
  }
  // Everything so far is the engine's own: a consulted file cannot redefine it.
  for (internal::Predicate* p : engine->program_->AllPredicates())
    if (p->foreign.load()) p->system.store(true);
  if (options.load_library) {
    for (const internal::LibraryText& t : internal::LibraryTexts()) {
      std::vector<Diagnostic> diags;
      Status st = engine->ConsultText(t.text, t.file, &diags);
      if (!st.ok())
        return Status(StatusCode::kInternal,
                      "bundled " + std::string(t.file) + ": " + st.message());
    }
  }
  return engine;
}

void Engine::RegisterDet(std::string_view name, uint32_t arity, DetFn fn) {
  internal::Predicate* p = program_->Lookup(internal::Intern(name), arity);
  p->nondet = nullptr;
  p->det = std::move(fn);
  p->arith.store(0);  // the solver's inline is/2 and comparisons no longer apply
  p->foreign.store(true);
  p->defined.store(true);
}

void Engine::RegisterNondet(std::string_view name, uint32_t arity, NondetFn fn) {
  internal::Predicate* p = program_->Lookup(internal::Intern(name), arity);
  p->det = nullptr;
  p->nondet = std::move(fn);
  p->arith.store(0);
  p->foreign.store(true);
  p->defined.store(true);
}

void Engine::RegisterAll(const BuiltinRegistry& registry) {
  for (const BuiltinRegistry::Entry& e : registry.entries()) {
    if (e.det) {
      RegisterDet(e.name, e.arity, e.det);
    } else {
      RegisterNondet(e.name, e.arity, e.nondet);
    }
  }
}

Result<Query> Engine::StartQuery(std::string_view goal, QueryOptions options) {
  Query q;
  q.m_ = std::make_unique<Machine>(program_.get(), this, std::move(options));
  Machine& m = *q.m_;
  // The goal text's atoms are the query's own, freed with it.
  internal::AtomScopeGuard atoms(&m.atom_scope());
  internal::Reader reader(goal, program_->ops(), m.read_options());
  internal::ReadTerm rt;
  internal::SyntaxError err;
  if (!reader.ReadSingle(m.heap(), &rt, &err)) {
    return InvalidArgumentError("syntax error in goal at column " + std::to_string(err.column) +
                                ": " + err.message + " (goal: " + std::string(goal) + ")");
  }
  for (const auto& [name, cell] : rt.var_names) {
    if (name[0] == '_') continue;
    q.names_.push_back(name);
    m.query_vars().push_back(m.Deref(cell).value);
  }
  for (const auto& [name, value] : m.options().bindings) {
    bool found = false;
    for (const auto& [vname, cell] : rt.var_names) {
      if (vname == name) {
        Cell v = internal::CopyTermInto(value.cells(), value.root(), m.heap());
        if (!m.Unify(cell, v))
          return InvalidArgumentError("binding for " + name + " does not unify");
        found = true;
      }
    }
    if (!found)
      return InvalidArgumentError("binding for " + name + ": no such variable in the goal");
  }
  m.SetGoal(rt.term);
  return q;
}

Result<Query> Engine::StartQuery(const OwnedTerm& goal, QueryOptions options) {
  Query q;
  q.m_ = std::make_unique<Machine>(program_.get(), this, std::move(options));
  Machine& m = *q.m_;
  Cell g = internal::CopyTermInto(goal.cells(), goal.root(), m.heap());
  std::vector<uint64_t> vars;
  internal::TermVariables(m.heap(), g, vars);
  for (size_t i = 0; i < vars.size(); ++i) {
    q.names_.push_back("_" + std::to_string(i));
    m.query_vars().push_back(vars[i]);
  }
  m.SetGoal(g);
  return q;
}

Result<bool> Engine::RunOnce(std::string_view goal, QueryOptions options) {
  SOMKB_ASSIGN_OR_RETURN(Query q, StartQuery(goal, std::move(options)));
  return q.Next();
}

Status Engine::ConsultFile(const std::filesystem::path& path,
                           std::vector<Diagnostic>* diagnostics) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return NotFoundError("cannot read " + path.string() + "; check the path and permissions");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  std::string file = path.string();
  {
    // Reconsult: a file loaded again replaces its own predicates.
    std::lock_guard<std::mutex> lock(program_->db_mutex());
    auto it = program_->file_preds.find(file);
    if (it != program_->file_preds.end()) {
      for (internal::Predicate* p : it->second) program_->EraseAll(p);
      program_->file_preds.erase(it);
    }
  }
  std::vector<std::string>& stack = internal::ConsultStack();
  std::error_code ec;
  std::filesystem::path abs = std::filesystem::absolute(path, ec);
  stack.push_back(ec ? file : abs.string());
  struct Pop {
    std::vector<std::string>& s;
    ~Pop() { s.pop_back(); }
  } pop{stack};
  return ConsultText(text, file, diagnostics);
}

Status Engine::ConsultText(std::string_view text,
                           std::string_view file,
                           std::vector<Diagnostic>* diagnostics) {
  using internal::Atoms;
  std::vector<Diagnostic> local;
  std::vector<Diagnostic>& diags = diagnostics ? *diagnostics : local;
  size_t first_diag = diags.size();
  internal::ConsultState st;
  st.file = std::string(file);
  st.diagnostics = &diags;
  auto add = [&](Diagnostic::Severity sev, int line, int col, std::string msg) {
    diags.push_back(Diagnostic{sev, SourceLocation{std::string(file), line, col}, std::move(msg)});
  };
  std::vector<std::pair<OwnedTerm, std::pair<int, int>>> init_goals;
  // Indexes in diags of the warnings for failed directives: they make the
  // consult fail like errors do.
  std::set<size_t> failed_directives;
  auto directive_options = [] {
    QueryOptions o;
    if (const std::any* ctx = internal::ConsultContext()) o.user_context = *ctx;
    return o;
  };
  auto run_goal = [&](const OwnedTerm& goal, int line, int col) {
    auto q = StartQuery(goal, directive_options());
    if (!q.ok()) {
      add(Diagnostic::Severity::kError, line, col, q.status().message());
      return;
    }
    Result<bool> r = q->Next();
    if (!r.ok()) {
      if (q->halt_code()) return;
      add(Diagnostic::Severity::kError, line, col, DescribeError(q->exception()));
      failed_directives.insert(diags.size());
      add(Diagnostic::Severity::kWarning, line, col,
          "Goal (directive) failed: user:" + goal.ToString());
    } else if (!*r) {
      failed_directives.insert(diags.size());
      add(Diagnostic::Severity::kWarning, line, col,
          "Goal (directive) failed: user:" + goal.ToString());
    }
  };

  // Runs `goal` and returns its first solution's value of variable `var`
  // (the goal's last argument), or nullopt when it fails or raises.
  auto solve = [&](const OwnedTerm& goal, int line, int col) -> std::optional<OwnedTerm> {
    auto q = StartQuery(goal, directive_options());
    if (!q.ok()) return std::nullopt;
    Result<bool> r = q->Next();
    if (!r.ok()) {
      add(Diagnostic::Severity::kError, line, col, DescribeError(q->exception()));
      return std::nullopt;
    }
    if (!*r) return std::nullopt;
    if (q->variable_names().empty()) return OwnedTerm::Atom("true");
    return OwnedTerm::Copy(q->value(q->variable_names().size() - 1));
  };

  internal::ReadOptions ro;
  ro.double_quotes = program_->double_quotes.load();
  internal::Reader reader(text, program_->ops(), ro);
  internal::Store store;
  AtomId neck = internal::Intern(":-");
  AtomId query = internal::Intern("?-");
  AtomId init = internal::Intern("initialization");
  // Conditional compilation (:- if/elif/else/endif): one entry per open if.
  struct Cond {
    bool taking;         // clauses are read in the current branch
    bool done;           // a branch was taken (or the parent skips)
    bool parent_taking;  // the enclosing branch is taken
  };
  std::vector<Cond> conds;
  auto taking = [&] { return conds.empty() || conds.back().taking; };
  // Code written for SWI-Prolog (a module, use_module, rdf_meta or a test
  // unit): rdf_meta-declared arguments of its clauses are expanded.
  bool swi_code = false;
  std::string unit;  // the open plunit unit, "" outside begin_tests/end_tests
  const internal::Predicate* rdf_meta_table = program_->Find(internal::Intern("$rdf_meta"), 3);
  auto is = [](TermRef t, std::string_view name, uint32_t arity) {
    return arity == 0 ? t.IsAtom() && t.AtomText() == name
                      : t.IsCompound() && t.Name() == name && t.Arity() == arity;
  };
  while (true) {
    store.clear();
    store.push_back(internal::MakeAtomCell(Atoms().nil));
    internal::ReadTerm rt;
    internal::SyntaxError err;
    int res = reader.Next(store, &rt, &err);
    if (res == 0) break;
    if (res < 0) {
      add(Diagnostic::Severity::kError, err.line, err.column, "syntax error: " + err.message);
      continue;
    }
    if (!rt.singletons.empty()) {
      std::string names;
      for (const std::string& s : rt.singletons) names += (names.empty() ? "" : ",") + s;
      add(Diagnostic::Severity::kWarning, rt.line, rt.column,
          "Singleton variables: [" + names + "]");
    }
    Cell t = internal::Deref(store, rt.term);
    if (t.tag == internal::kStr && store[t.value].aux == 1 &&
        (internal::AtomOf(store[t.value]) == neck || internal::AtomOf(store[t.value]) == query)) {
      Cell goal = internal::Deref(store, store[t.value + 1]);
      OwnedTerm g = OwnedTerm::Copy(TermRef(&store, goal));
      TermRef gr = g.ref();
      if (is(gr, "if", 1) || is(gr, "elif", 1) || is(gr, "else", 0) || is(gr, "endif", 0)) {
        auto holds = [&] {
          return solve(OwnedTerm::Compound("once", {OwnedTerm::Copy(gr.Arg(0))}), rt.line,
                       rt.column)
              .has_value();
        };
        if (is(gr, "if", 1)) {
          if (!taking()) {
            conds.push_back({false, true, false});
          } else {
            bool v = holds();
            conds.push_back({v, v, true});
          }
        } else if (conds.empty()) {
          add(Diagnostic::Severity::kError, rt.line, rt.column,
              "`" + gr.ToString() + "' without :- if(Cond); add the if or remove this line");
        } else if (is(gr, "elif", 1)) {
          Cond& c = conds.back();
          c.taking = false;
          if (c.parent_taking && !c.done) c.taking = c.done = holds();
        } else if (is(gr, "else", 0)) {
          Cond& c = conds.back();
          c.taking = c.parent_taking && !c.done;
          c.done = true;
        } else {
          conds.pop_back();
        }
        continue;
      }
      if (!taking()) continue;
      if (is(gr, "module", 2)) {
        swi_code = true;
        st.module_file = true;
        // Exported operators are global, as in the user module of SWI-Prolog.
        for (TermRef e = gr.Arg(1); e.IsListCell(); e = e.Arg(1))
          if (is(e.Arg(0), "op", 3)) run_goal(OwnedTerm::Copy(e.Arg(0)), rt.line, rt.column);
        continue;
      }
      if (is(gr, "use_module", 1) || is(gr, "use_module", 2) || is(gr, "rdf_meta", 1))
        swi_code = true;
      if (is(gr, "begin_tests", 1) || is(gr, "begin_tests", 2)) {
        swi_code = true;
        unit = gr.Arg(0).ToString();
        run_goal(OwnedTerm::Compound("$plunit_begin", {OwnedTerm::Copy(gr.Arg(0)),
                                                       gr.Arity() == 2 ? OwnedTerm::Copy(gr.Arg(1))
                                                                       : OwnedTerm::Atom("[]")}),
                 rt.line, rt.column);
        continue;
      }
      if (is(gr, "end_tests", 1)) {
        unit.clear();
        continue;
      }
      // Declarations of user files may name Module:Name/Arity or a native.
      const bool library_text = file.rfind("library/", 0) == 0;
      for (std::string_view decl : {"dynamic", "discontiguous", "multifile", "thread_local"}) {
        if (!library_text && is(gr, decl, 1)) {
          g = OwnedTerm::Compound("$declare",
                                  {OwnedTerm::Atom(decl == "thread_local" ? "dynamic" : decl),
                                   OwnedTerm::Copy(gr.Arg(0))});
          gr = g.ref();
          break;
        }
      }
      if (gr.IsCompound() && gr.NameAtom() == init && (gr.Arity() == 1 || gr.Arity() == 2)) {
        init_goals.emplace_back(OwnedTerm::Copy(gr.Arg(0)), std::make_pair(rt.line, rt.column));
      } else {
        run_goal(g, rt.line, rt.column);
      }
      internal::ReadOptions now;
      now.double_quotes = program_->double_quotes.load();
      reader.set_options(now);
      continue;
    }
    if (!taking()) continue;
    st.line = rt.line;
    st.column = rt.column;
    std::optional<OwnedTerm> expanded;
    if (swi_code && rdf_meta_table != nullptr) {
      expanded = solve(OwnedTerm::Compound("$rdf_meta_expand",
                                           {OwnedTerm::Copy(TermRef(&store, t)), OwnedTerm::Var()}),
                       rt.line, rt.column);
    }
    if (is(TermRef(&store, t), "-->", 2)) {
      // A DCG rule: library/dcg.pl translates it (after any rdf_meta expansion).
      OwnedTerm rule = expanded ? std::move(*expanded) : OwnedTerm::Copy(TermRef(&store, t));
      expanded =
          solve(OwnedTerm::Compound("dcg_translate_rule", {std::move(rule), OwnedTerm::Var()}),
                rt.line, rt.column);
      if (!expanded) {
        add(Diagnostic::Severity::kError, rt.line, rt.column,
            "cannot translate this DCG rule (Head --> Body); check its head and body");
        continue;
      }
    }
    TermRef clause = expanded ? expanded->ref() : TermRef(&store, t);
    if (!unit.empty()) {
      TermRef head = clause;
      if (is(head, ":-", 2)) head = head.Arg(0);
      if (is(head, "test", 1) || is(head, "test", 2)) {
        run_goal(
            OwnedTerm::Compound("$plunit_add", {OwnedTerm::Atom(unit), OwnedTerm::Copy(clause)}),
            rt.line, rt.column);
        continue;
      }
    }
    internal::ClauseError e = program_->AddClause(*clause.store(), clause.cell(), true, true, &st);
    if (!e.ok())
      add(Diagnostic::Severity::kError, e.line, e.column,
          ClauseErrorText(e, *clause.store(), clause.cell()));
  }
  if (!conds.empty())
    add(Diagnostic::Severity::kError, 0, 0,
        std::to_string(conds.size()) + " :- if(Cond) without :- endif; close each with :- endif");
  if (!st.replaced_static.empty()) {
    std::string names;
    for (const internal::Predicate* p : st.replaced_static)
      names += (names.empty() ? "" : ", ") + std::string(internal::Name(p->name)) + "/" +
               std::to_string(p->arity);
    add(Diagnostic::Severity::kWarning, 0, 0,
        "module redefines " + names + " that another file defined; its definitions are used");
  }
  if (!st.replaced_foreign.empty()) {
    std::string names;
    for (const internal::Predicate* p : st.replaced_foreign)
      names += (names.empty() ? "" : ", ") + std::string(internal::Name(p->name)) + "/" +
               std::to_string(p->arity);
    add(Diagnostic::Severity::kWarning, 0, 0,
        "redefines somkb's native " + names + "; this file's definitions are used from now on");
  }
  for (const auto& [goal, pos] : init_goals) run_goal(goal, pos.first, pos.second);

  std::string all;
  bool error = false;
  for (size_t i = first_diag; i < diags.size(); ++i) {
    if (diags[i].severity == Diagnostic::Severity::kError || failed_directives.count(i) != 0) {
      error = true;
    }
    if (!all.empty()) all += "\n";
    all += diags[i].ToString();
  }
  if (error) return InvalidArgumentError(all);
  return Status::Ok();
}

std::string Engine::DescribeError(TermRef ball) {
  if (!(ball.IsCompound() && ball.Name() == "error" && ball.Arity() == 2)) {
    return "Unknown message: " + ball.ToString();
  }
  TermRef f = ball.Arg(0);
  TermRef ctx = ball.Arg(1);
  std::string where;
  if (ctx.IsCompound() && ctx.Name() == "context" && ctx.Arity() == 2 && !ctx.Arg(0).IsVar()) {
    where = PredIndicatorText(ctx.Arg(0)) + ": ";
  }
  std::string name = f.IsCompound() ? std::string(f.Name())
                     : f.IsAtom()   ? std::string(f.AtomText())
                                    : "";
  if (name == "instantiation_error") return where + "Arguments are not sufficiently instantiated";
  if (name == "existence_error" && f.Arity() == 2 && f.Arg(0).IsAtom() &&
      f.Arg(0).AtomText() == "procedure") {
    return where + "Unknown procedure: " + f.Arg(1).ToString();
  }
  if (name == "evaluation_error" && f.Arity() == 1) {
    return where + "Arithmetic: evaluation error: `" + f.Arg(0).ToString() + "'";
  }
  if (name == "type_error" && f.Arity() == 2) {
    return where + "Type error: `" + f.Arg(0).ToString() + "' expected, found `" +
           f.Arg(1).ToString() + "'";
  }
  if (name == "domain_error" && f.Arity() == 2) {
    return where + "Domain error: `" + f.Arg(0).ToString() + "' expected, found `" +
           f.Arg(1).ToString() + "'";
  }
  if (name == "permission_error" && f.Arity() == 3) {
    return where + "No permission to " + f.Arg(0).ToString() + " " + f.Arg(1).ToString() + " `" +
           f.Arg(2).ToString() + "'";
  }
  if (name == "resource_error" && f.Arity() == 1) {
    return where + "Not enough resources: " + f.Arg(0).ToString();
  }
  if (name == "syntax_error" && f.Arity() == 1)
    return where + "Syntax error: " + f.Arg(0).ToString();
  if (name == "existence_error" && f.Arity() == 2) {
    return where + f.Arg(0).ToString() + " `" + f.Arg(1).ToString() + "' does not exist";
  }
  return where + "Unknown error term: " + f.ToString();
}

}  // namespace somkb::engine
