// SPDX-License-Identifier: BSD-3-Clause
//
// The RDF predicates as SWI-Prolog's semweb defines them, over the store:
// rdf/3,4, rdf_has/3, owl_has/3, rdfs_subclass_of/2, rdfs_individual_of/2,
// owl_individual_of/2, rdf_assert/3,4, rdf_retractall/3,4,
// rdf_register_prefix/2, rdf_global_id/2, somkb_computable/2.
//
// Terms: a resource is an atom holding its full IRI, or prefix:Local (expanded
// with the registered prefixes, as semweb's rdf_meta does); a blank node is
// the atom '_:label'. A literal is returned as literal(type(Type, Lexical))
// (Lexical an atom, as semweb returns it), literal(lang(Lang, Lexical)) for a
// language-tagged one and literal(Lexical) for an xsd:string. As an input
// pattern the object may also be
//   - a number: matches every numeric literal with that value (any numeric
//     datatype, or a unit datatype: the value as written, not converted);
//   - a string or literal(Atom): matches literals with that lexical form;
//   - literal(type(T, V)) / literal(lang(L, V)) with parts bound or not.
// Each call with a bound subject, predicate or object is one index range
// scan of the store (rdf_has: one per sub-/inverse property).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <deque>

#include "reason/kb_internal.h"

namespace somkb::reason::internal {
namespace {

using engine::CallContext;
using engine::Outcome;
using engine::TermRef;
using store::Quad;
using store::QuadPattern;

constexpr std::string_view kXsdString = "http://www.w3.org/2001/XMLSchema#string";
constexpr std::string_view kLangString = "http://www.w3.org/1999/02/22-rdf-syntax-ns#langString";

// A parsed object-argument pattern, checked in C++ before anything is unified
// (so that a failing candidate leaves no bindings behind).
struct ObjectPattern {
  enum class Kind { kAny, kId, kNumber, kLexical, kLiteral } kind = Kind::kAny;
  TermId id = 0;
  double number = 0;
  std::optional<std::string> lexical;   // kLexical / kLiteral
  std::optional<std::string> datatype;  // kLiteral: type(T, _) bound
  std::optional<std::string> language;  // kLiteral: lang(L, _) bound
  bool want_lang = false;               // kLiteral: lang(_, _) form
  bool want_type = false;               // kLiteral: type(_, _) form
  bool unify = true;                    // whether the object argument gets unified
  bool impossible = false;              // bound to something the store cannot hold
};

std::string AtomicText(CallContext& ctx, TermRef t) {
  if (t.IsAtom()) return std::string(t.AtomText());
  if (t.IsString()) return t.StringValue();
  if (t.IsNumber()) return ctx.ToText(t, engine::WriteOptions{.quoted = false});
  ctx.ThrowTypeError("atomic", t);
}

std::optional<double> LexicalNumber(std::string_view s) {
  double x = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return x;
}

ObjectPattern ParseObject(CallContext& ctx, TermRef o) {
  ObjectPattern pat;
  if (o.IsVar()) return pat;
  if (o.IsNumber()) {
    pat.kind = ObjectPattern::Kind::kNumber;
    pat.number = o.NumberValue();
    pat.unify = false;
    return pat;
  }
  if (o.IsString()) {
    pat.kind = ObjectPattern::Kind::kLexical;
    pat.lexical = o.StringValue();
    pat.unify = false;
    return pat;
  }
  if (o.IsCompound() && o.Name() == "literal" && o.Arity() == 1) {
    TermRef v = o.Arg(0);
    pat.kind = ObjectPattern::Kind::kLiteral;
    if (v.IsVar()) return pat;
    if (v.IsCompound() && v.Arity() == 2 && (v.Name() == "type" || v.Name() == "lang")) {
      const bool is_type = v.Name() == "type";
      (is_type ? pat.want_type : pat.want_lang) = true;
      TermRef a = v.Arg(0);
      if (!a.IsVar()) {
        std::string text;
        if (is_type) {
          auto iri = ResourceArg(ctx, a);
          text = *iri;
        } else {
          text = AtomicText(ctx, a);
        }
        (is_type ? pat.datatype : pat.language) = text;
      }
      if (!v.Arg(1).IsVar()) pat.lexical = AtomicText(ctx, v.Arg(1));
      return pat;
    }
    pat.lexical = AtomicText(ctx, v);
    // Ground, so nothing to bind; and literal(V) matches "V"^^xsd:string too
    // (which reads back as literal(type(xsd:string, V)), not unifiable with it).
    pat.unify = false;
    return pat;
  }
  bool unknown = false;
  auto id = ResourceId(ctx, o, &unknown);
  if (unknown) {
    pat.impossible = true;
    return pat;
  }
  pat.kind = ObjectPattern::Kind::kId;
  pat.id = *id;
  pat.unify = false;
  return pat;
}

bool Accepts(const ObjectPattern& pat, const store::Snapshot& snap, TermId o) {
  switch (pat.kind) {
    case ObjectPattern::Kind::kAny:
      return true;
    case ObjectPattern::Kind::kId:
      return o == pat.id;
    case ObjectPattern::Kind::kNumber: {
      store::TermView v = snap.Get(o);
      if (!v.is_literal()) return false;
      std::optional<double> x = v.AsDouble();
      if (!x) x = LexicalNumber(v.value);
      if (!x || *x != pat.number) return false;
      return !pat.datatype || v.datatype == *pat.datatype;
    }
    case ObjectPattern::Kind::kLexical: {
      store::TermView v = snap.Get(o);
      return v.is_literal() && v.value == *pat.lexical;
    }
    case ObjectPattern::Kind::kLiteral: {
      store::TermView v = snap.Get(o);
      if (!v.is_literal()) return false;
      if (pat.lexical && v.value != *pat.lexical) return false;
      const bool has_lang = !v.language.empty();
      if (pat.want_lang && !has_lang) return false;
      // A plain xsd:string literal matches type(T, V) too (it is given as
      // literal(type(xsd:string, V)) then): somkb's own writers add strings
      // untyped where KnowRob's OWL files type them (computable:command).
      if (pat.want_type && has_lang) return false;
      if (pat.language && v.language != *pat.language) return false;
      if (pat.datatype && v.datatype != *pat.datatype) return false;
      return true;
    }
  }
  return false;
}

// Solutions materialised on the first call and handed out on redo; column c
// is unified with argument arg[c] (-1: not unified, the argument was bound).
struct Rows {
  std::vector<std::array<TermId, 4>> rows;
  std::array<int, 4> arg{-1, -1, -1, -1};
  size_t pos = 0;
  int typed_col = -1;  // an xsd:string in this column is given as literal(type(xsd:string, V))
};

Outcome Emit(CallContext& ctx, Rows& r) {
  if (r.pos >= r.rows.size()) return Outcome::kFail;
  const auto& row = r.rows[r.pos++];
  for (int c = 0; c < 4; ++c) {
    if (r.arg[c] < 0) continue;
    // Candidates were checked in C++ first, so this fails only for a
    // variable repeated inside a literal pattern; the solution then fails.
    TermRef value = ToProlog(ctx, row[c]);
    if (c == r.typed_col && value.IsCompound() && value.Arg(0).IsAtom()) {
      TermRef args[2] = {ctx.MakeAtom(kXsdString), value.Arg(0)};
      TermRef one[1] = {ctx.MakeCompound("type", args)};
      value = ctx.MakeCompound("literal", one);
    }
    if (!ctx.UnifyArg(static_cast<uint32_t>(r.arg[c]), value)) {
      return r.pos < r.rows.size() ? Outcome::kFail : Outcome::kFail;
    }
  }
  return r.pos < r.rows.size() ? Outcome::kRetry : Outcome::kTrue;
}

Outcome Start(CallContext& ctx, Rows rows) {
  if (rows.rows.empty()) return Outcome::kFail;
  ctx.redo_state() = std::move(rows);
  return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
}

void SortUnique(std::vector<std::array<TermId, 4>>* v) {
  std::sort(v->begin(), v->end());
  v->erase(std::unique(v->begin(), v->end()), v->end());
}

// Same unbound variable in two argument positions?
bool SameVar(CallContext& ctx, TermRef a, TermRef b) {
  return a.IsVar() && b.IsVar() && ctx.Compare(a, b) == 0;
}

// rdf(S, P, O) and rdf(S, P, O, G): the asserted quads.
Outcome Rdf(CallContext& ctx, bool with_graph) {
  if (!ctx.first_call()) return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  bool unknown = false;
  auto s = ResourceId(ctx, ctx.Arg(0), &unknown);
  auto p = ResourceId(ctx, ctx.Arg(1), &unknown);
  ObjectPattern op = ParseObject(ctx, ctx.Arg(2));
  std::optional<TermId> g;
  if (with_graph) g = ResourceId(ctx, ctx.Arg(3), &unknown);
  if (unknown || op.impossible) return Outcome::kFail;
  const bool so = SameVar(ctx, ctx.Arg(0), ctx.Arg(2));
  const bool sp = SameVar(ctx, ctx.Arg(0), ctx.Arg(1));
  Rows rows;
  QuadPattern pat{.s = s.value_or(store::kAny),
                  .p = p.value_or(store::kAny),
                  .o = op.kind == ObjectPattern::Kind::kId ? op.id : store::kAny,
                  .g = g.value_or(store::kAny)};
  qs.snap.Scan(pat, [&](const Quad& q) {
    if (!Accepts(op, qs.snap, q.o)) return true;
    if ((so && q.s != q.o) || (sp && q.s != q.p)) return true;
    rows.rows.push_back({q.s, q.p, q.o, with_graph ? q.g : 0});
    return true;
  });
  // Without the graph a triple stored in two graphs is one solution, as in semweb.
  if (!with_graph) SortUnique(&rows.rows);
  rows.arg = {s ? -1 : 0, p ? -1 : 1, op.unify ? 2 : -1, (with_graph && !g) ? 3 : -1};
  if (op.want_type) rows.typed_col = 2;
  return Start(ctx, std::move(rows));
}

// Subject/object pairs of P (with its sub-properties, inverses and symmetry),
// restricted to the bound ones. One range scan per property variant.
void HasPairs(const QueryState& qs,
              TermId p,
              std::optional<TermId> s,
              std::optional<TermId> o,
              std::vector<std::pair<TermId, TermId>>* out) {
  const Derived& d = *qs.derived;
  for (TermId sub : d.Down(d.sub_props, p)) {
    qs.snap.Scan(QuadPattern{.s = s.value_or(store::kAny), .p = sub, .o = o.value_or(store::kAny)},
                 [&](const Quad& q) {
                   out->emplace_back(q.s, q.o);
                   return true;
                 });
    std::vector<TermId> reverse;
    if (auto inv = d.inverse_of.find(sub); inv != d.inverse_of.end()) reverse = inv->second;
    if (d.symmetric.count(sub) != 0) reverse.push_back(sub);
    for (TermId q_prop : reverse) {
      qs.snap.Scan(
          QuadPattern{.s = o.value_or(store::kAny), .p = q_prop, .o = s.value_or(store::kAny)},
          [&](const Quad& q) {
            if (qs.snap.Get(q.s).is_literal()) return true;
            out->emplace_back(q.o, q.s);
            return true;
          });
    }
  }
}

bool IsTransitive(const Derived& d, TermId p) { return d.transitive.count(p) != 0; }

// rdf_has(S, P, O) (transitive = false) and owl_has(S, P, O) (true).
Outcome Has(CallContext& ctx, bool owl) {
  if (!ctx.first_call()) return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  bool unknown = false;
  auto s = ResourceId(ctx, ctx.Arg(0), &unknown);
  auto p = ResourceId(ctx, ctx.Arg(1), &unknown);
  ObjectPattern op = ParseObject(ctx, ctx.Arg(2));
  if (unknown || op.impossible) return Outcome::kFail;
  if (!p) {
    // Unbound property: every asserted triple, as rdf/3.
    return Rdf(ctx, /*with_graph=*/false);
  }
  std::optional<TermId> o;
  if (op.kind == ObjectPattern::Kind::kId) o = op.id;
  std::vector<std::pair<TermId, TermId>> pairs;
  if (owl && IsTransitive(*qs.derived, *p)) {
    // Breadth-first closure from the bound end (or from every subject).
    auto closure_from = [&](TermId start, bool forward) {
      std::vector<TermId> frontier{start};
      std::unordered_set<TermId> seen;
      while (!frontier.empty()) {
        std::vector<std::pair<TermId, TermId>> step;
        for (TermId n : frontier) {
          if (forward) {
            HasPairs(qs, *p, n, std::nullopt, &step);
          } else {
            HasPairs(qs, *p, std::nullopt, n, &step);
          }
        }
        frontier.clear();
        for (const auto& [a, b] : step) {
          TermId reached = forward ? b : a;
          if (seen.insert(reached).second) {
            frontier.push_back(reached);
            pairs.emplace_back(forward ? start : reached, forward ? reached : start);
          }
        }
      }
    };
    if (s) {
      closure_from(*s, true);
    } else if (o) {
      closure_from(*o, false);
    } else {
      std::vector<std::pair<TermId, TermId>> direct;
      HasPairs(qs, *p, std::nullopt, std::nullopt, &direct);
      std::vector<TermId> subjects;
      for (const auto& pr : direct) subjects.push_back(pr.first);
      std::sort(subjects.begin(), subjects.end());
      subjects.erase(std::unique(subjects.begin(), subjects.end()), subjects.end());
      for (TermId subj : subjects) closure_from(subj, true);
    }
  } else {
    HasPairs(qs, *p, s, o, &pairs);
  }
  const bool so = SameVar(ctx, ctx.Arg(0), ctx.Arg(2));
  Rows rows;
  for (const auto& [a, b] : pairs) {
    if (s && a != *s) continue;
    if (!Accepts(op, qs.snap, b)) continue;
    if (so && a != b) continue;
    rows.rows.push_back({a, b, 0, 0});
  }
  SortUnique(&rows.rows);
  rows.arg = {s ? -1 : 0, op.unify ? 2 : -1, -1, -1};
  if (op.want_type) rows.typed_col = 1;
  return Start(ctx, std::move(rows));
}

// rdfs_subclass_of(Sub, Super): reflexive-transitive rdfs:subClassOf.
Outcome SubclassOf(CallContext& ctx) {
  if (!ctx.first_call()) return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  const Derived& d = *qs.derived;
  bool unknown = false;
  auto sub = ResourceId(ctx, ctx.Arg(0), &unknown);
  auto super = ResourceId(ctx, ctx.Arg(1), &unknown);
  if (unknown) return Outcome::kFail;
  Rows rows;
  if (sub) {
    for (TermId c : d.Down(d.super_classes, *sub)) {
      if (!super || c == *super) rows.rows.push_back({*sub, c, 0, 0});
    }
  } else if (super) {
    for (TermId c : d.Down(d.sub_classes, *super)) rows.rows.push_back({c, *super, 0, 0});
  } else {
    for (const auto& [c, parents] : d.super_classes) {
      for (TermId up : d.Down(d.super_classes, c)) rows.rows.push_back({c, up, 0, 0});
    }
    SortUnique(&rows.rows);
  }
  rows.arg = {sub ? -1 : 0, super ? -1 : 1, -1, -1};
  return Start(ctx, std::move(rows));
}

// rdfs_individual_of(X, C): X has a type that is C or a subclass of it.
Outcome IndividualOf(CallContext& ctx) {
  if (!ctx.first_call()) return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  const Derived& d = *qs.derived;
  bool unknown = false;
  auto x = ResourceId(ctx, ctx.Arg(0), &unknown);
  auto c = ResourceId(ctx, ctx.Arg(1), &unknown);
  auto type = qs.snap.LookupIri("http://www.w3.org/1999/02/22-rdf-syntax-ns#type");
  if (unknown || !type) return Outcome::kFail;
  Rows rows;
  if (c && !x) {
    for (TermId cls : d.Down(d.sub_classes, *c)) {
      qs.snap.Scan(QuadPattern{.p = *type, .o = cls}, [&](const Quad& q) {
        rows.rows.push_back({q.s, *c, 0, 0});
        return true;
      });
    }
  } else {
    qs.snap.Scan(QuadPattern{.s = x.value_or(store::kAny), .p = *type}, [&](const Quad& q) {
      for (TermId up : d.Down(d.super_classes, q.o)) {
        if (!c || up == *c) rows.rows.push_back({q.s, up, 0, 0});
      }
      return true;
    });
  }
  SortUnique(&rows.rows);
  rows.arg = {x ? -1 : 0, c ? -1 : 1, -1, -1};
  return Start(ctx, std::move(rows));
}

// A Prolog term as an RDF term to write (rdf_assert/3,4).
store::Term ToStoreTerm(CallContext& ctx, TermRef t) {
  if (t.IsVar()) ctx.ThrowInstantiationError();
  if (t.IsInt()) return store::Term::Integer(t.IntValue());
  if (t.IsFloat()) return store::Term::Double(t.FloatValue());
  if (t.IsString()) return store::Term::Literal(t.StringValue());
  if (t.IsCompound() && t.Name() == "literal" && t.Arity() == 1) {
    TermRef v = t.Arg(0);
    if (v.IsCompound() && v.Arity() == 2 && v.Name() == "type") {
      auto dt = ResourceArg(ctx, v.Arg(0));
      if (!dt) ctx.ThrowInstantiationError();
      // literal(type(xsd:string, V)) stays typed, as SWI keeps it apart from literal(V).
      if (*dt == kXsdString) return store::Term::TypedString(AtomicText(ctx, v.Arg(1)));
      return store::Term::Literal(AtomicText(ctx, v.Arg(1)), *dt);
    }
    if (v.IsCompound() && v.Arity() == 2 && v.Name() == "lang") {
      return store::Term::LangLiteral(AtomicText(ctx, v.Arg(1)), AtomicText(ctx, v.Arg(0)));
    }
    return store::Term::Literal(AtomicText(ctx, v));
  }
  auto iri = ResourceArg(ctx, t);
  if (iri->rfind("_:", 0) == 0) return store::Term::Blank(iri->substr(2));
  return store::Term::Iri(*iri);
}

std::string GraphText(CallContext& ctx, TermRef g) {
  auto iri = ResourceArg(ctx, g);
  if (!iri) ctx.ThrowInstantiationError();
  if (*iri == "T") return std::string(store::kTerminologyGraph);
  if (*iri == "A") return std::string(store::kAssertionGraph);
  if (*iri == "S") return std::string(store::kSpatialGraph);
  return *iri;
}

bool Assert(CallContext& ctx, bool with_graph) {
  QueryState& qs = State(ctx);
  qs.RefuseWrite(ctx, "rdf_assert", with_graph ? 4 : 3);
  store::Term s = ToStoreTerm(ctx, ctx.Arg(0));
  store::Term p = ToStoreTerm(ctx, ctx.Arg(1));
  store::Term o = ToStoreTerm(ctx, ctx.Arg(2));
  if (!p.is_iri()) ctx.ThrowTypeError("rdf_property", ctx.Arg(1));
  if (s.is_literal()) ctx.ThrowTypeError("rdf_resource", ctx.Arg(0));
  std::string g = with_graph ? GraphText(ctx, ctx.Arg(3)) : std::string(store::kAssertionGraph);
  store::WriteBatch batch;
  batch.Add(s, p, o, store::Term::Iri(g));
  Status st = qs.kb->CommitBatch(batch);
  if (!st.ok()) ctx.ThrowResourceError("rdf_store: " + st.message());
  qs.Refresh();
  return true;
}

// The stored quads that the subject, predicate, object (and graph) arguments
// of rdf_retractall/rdf_update match in the query's snapshot.
std::vector<Quad> MatchingQuads(CallContext& ctx, QueryState& qs, bool with_graph) {
  bool unknown = false;
  auto s = ResourceId(ctx, ctx.Arg(0), &unknown);
  auto p = ResourceId(ctx, ctx.Arg(1), &unknown);
  ObjectPattern op = ParseObject(ctx, ctx.Arg(2));
  std::optional<TermId> g;
  if (with_graph) g = ResourceId(ctx, ctx.Arg(3), &unknown);
  std::vector<Quad> hits;
  if (unknown || op.impossible) return hits;
  QuadPattern pat{.s = s.value_or(store::kAny),
                  .p = p.value_or(store::kAny),
                  .o = op.kind == ObjectPattern::Kind::kId ? op.id : store::kAny,
                  .g = g.value_or(store::kAny)};
  qs.snap.Scan(pat, [&](const Quad& q) {
    if (Accepts(op, qs.snap, q.o)) hits.push_back(q);
    return true;
  });
  return hits;
}

bool RetractAll(CallContext& ctx, bool with_graph) {
  QueryState& qs = State(ctx);
  qs.RefuseWrite(ctx, "rdf_retractall", with_graph ? 4 : 3);
  const std::vector<Quad> hits = MatchingQuads(ctx, qs, with_graph);
  if (hits.empty()) return true;
  store::WriteBatch batch;
  for (const Quad& q : hits) batch.Remove(q);
  Status st = qs.kb->CommitBatch(batch);
  if (!st.ok()) ctx.ThrowResourceError("rdf_store: " + st.message());
  qs.Refresh();
  return true;
}

// rdf_update(+S, +P, +O, [+G,] +Action): every matching triple has its
// subject, predicate, object or graph replaced, as Action = subject(S1),
// predicate(P1), object(O1) or graph(G1) says (SWI-Prolog's rdf_db); one
// transaction.
bool Update(CallContext& ctx, bool with_graph) {
  QueryState& qs = State(ctx);
  qs.RefuseWrite(ctx, "rdf_update", with_graph ? 5 : 4);
  TermRef action = ctx.Arg(with_graph ? 4 : 3);
  if (action.IsVar()) ctx.ThrowInstantiationError();
  if (!action.IsCompound() || action.Arity() != 1) ctx.ThrowDomainError("rdf_action", action);
  std::string_view what = action.Name();
  if (what != "subject" && what != "predicate" && what != "object" && what != "graph")
    ctx.ThrowDomainError("rdf_action", action);
  store::Term repl = what == "graph" ? store::Term::Iri(GraphText(ctx, action.Arg(0)))
                                     : ToStoreTerm(ctx, action.Arg(0));
  if (what == "subject" && repl.is_literal()) ctx.ThrowTypeError("rdf_resource", action.Arg(0));
  if (what == "predicate" && !repl.is_iri()) ctx.ThrowTypeError("rdf_property", action.Arg(0));
  const std::vector<Quad> hits = MatchingQuads(ctx, qs, with_graph);
  if (hits.empty()) return true;
  store::WriteBatch batch;
  const store::WriteBatch::Ref r = batch.Intern(repl);
  for (const Quad& q : hits) batch.Remove(q);
  for (const Quad& q : hits) {
    using W = store::WriteBatch;
    batch.Add(what == "subject" ? r : W::FromId(q.s), what == "predicate" ? r : W::FromId(q.p),
              what == "object" ? r : W::FromId(q.o), what == "graph" ? r : W::FromId(q.g));
  }
  Status st = qs.kb->CommitBatch(batch);
  if (!st.ok()) ctx.ThrowResourceError("rdf_store: " + st.message());
  qs.Refresh();
  return true;
}

bool RegisterPrefix(CallContext& ctx) {
  TermRef prefix = ctx.Arg(0);
  TermRef ns = ctx.Arg(1);
  if (prefix.IsVar() || ns.IsVar()) ctx.ThrowInstantiationError();
  if (!prefix.IsAtom()) ctx.ThrowTypeError("atom", prefix);
  // The prefix table is shared by every ask and tell.
  if (State(ctx).isolated) {
    TermRef pi[2] = {ctx.MakeAtom("rdf_register_prefix"), ctx.MakeInt(2)};
    ctx.ThrowPermissionError("modify", "program", ctx.MakeCompound("/", pi));
  }
  State(ctx).kb->prefixes().Register(std::string(prefix.AtomText()), AtomicText(ctx, ns));
  return true;
}

// rdf_global_id(?Prefix:Local, ?IRI): with IRI bound, its short form under
// a registered prefix (or the IRI itself); else the expansion of Prefix:Local.
bool GlobalId(CallContext& ctx) {
  TermRef iri = ctx.Arg(1);
  if (iri.IsVar()) {
    auto text = ResourceArg(ctx, ctx.Arg(0));
    if (!text) ctx.ThrowInstantiationError();
    return ctx.UnifyArg(1, ctx.MakeAtom(*text));
  }
  const std::string text = AtomicText(ctx, iri);
  TermRef short_form = ctx.Arg(0);
  std::vector<std::string> candidates;
  if (short_form.IsCompound() && short_form.Name() == ":" && short_form.Arity() == 2 &&
      short_form.Arg(0).IsAtom()) {
    candidates.emplace_back(short_form.Arg(0).AtomText());
  } else if (short_form.IsVar()) {
    candidates = {"knowrob", "rdf", "rdfs", "owl", "xsd", "unit"};
  } else {
    auto expanded = ResourceArg(ctx, short_form);
    return *expanded == text;
  }
  for (const std::string& p : candidates) {
    auto ns = State(ctx).kb->prefixes().Expand(p);
    if (ns && text.size() > ns->size() && text.compare(0, ns->size(), *ns) == 0) {
      TermRef args[2] = {ctx.MakeAtom(p), ctx.MakeAtom(text.substr(ns->size()))};
      return ctx.UnifyArg(0, ctx.MakeCompound(":", args));
    }
  }
  return short_form.IsVar() && ctx.UnifyArg(0, iri);
}

// somkb_computable(?Property, -Command): the Prolog predicates computing
// Property (or a sub-property), from computable:target/command declarations.
Outcome Computable(CallContext& ctx) {
  if (!ctx.first_call()) return Emit(ctx, std::any_cast<Rows&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  const Derived& d = *qs.derived;
  bool unknown = false;
  auto p = ResourceId(ctx, ctx.Arg(0), &unknown);
  if (unknown) return Outcome::kFail;
  // Commands are atoms, not store terms: unify them directly, one per call.
  std::vector<std::string> cmds;
  if (p) {
    for (TermId sub : d.Down(d.sub_props, *p)) {
      if (auto it = d.computables.find(sub); it != d.computables.end()) {
        cmds.insert(cmds.end(), it->second.begin(), it->second.end());
      }
    }
    if (cmds.empty()) return Outcome::kFail;
    std::sort(cmds.begin(), cmds.end());
    cmds.erase(std::unique(cmds.begin(), cmds.end()), cmds.end());
    std::vector<TermRef> items;
    for (const auto& c : cmds) items.push_back(ctx.MakeAtom(c));
    return ctx.UnifyArg(1, ctx.MakeList(items)) ? Outcome::kTrue : Outcome::kFail;
  }
  return Outcome::kFail;
}

}  // namespace

namespace {
thread_local KbImpl* t_consulting_kb = nullptr;
}  // namespace

ConsultScope::ConsultScope(KbImpl* kb) : previous_(t_consulting_kb) { t_consulting_kb = kb; }
ConsultScope::~ConsultScope() { t_consulting_kb = previous_; }

QueryState& State(CallContext& ctx) {
  const std::any& any = ctx.user_context();
  if (const auto* state = std::any_cast<std::shared_ptr<QueryState>>(&any)) return **state;
  if (t_consulting_kb != nullptr) {
    // A directive of a rule file being consulted: it sees the store as it is now.
    thread_local std::shared_ptr<QueryState> directive_state;
    if (!directive_state || directive_state->kb != t_consulting_kb) {
      directive_state = std::make_shared<QueryState>();
      directive_state->kb = t_consulting_kb;
    }
    directive_state->Refresh();
    directive_state->now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    return *directive_state;
  }
  ctx.ThrowPermissionError("access", "knowledge_base",
                           ctx.MakeAtom("no KB attached to this query"));
}

void QueryState::RefuseWrite(CallContext& ctx, const char* name, int arity) const {
  if (!read_only) return;
  TermRef pi[2] = {ctx.MakeAtom(name), ctx.MakeInt(arity)};
  ctx.ThrowPermissionError("modify", "knowledge_base", ctx.MakeCompound("/", pi));
}

void QueryState::Refresh() {
  snap = kb->store_ref().GetSnapshot();
  derived = kb->DerivedFor(snap);
}

Prefixes::Prefixes() {
  map_ = {{"rdf", "http://www.w3.org/1999/02/22-rdf-syntax-ns#"},
          {"rdfs", "http://www.w3.org/2000/01/rdf-schema#"},
          {"owl", "http://www.w3.org/2002/07/owl#"},
          {"xsd", "http://www.w3.org/2001/XMLSchema#"},
          {"knowrob", std::string(kKnowrob)},
          {"computable", std::string(kComputable)},
          {"qudt", "http://qudt.org/schema/qudt#"},
          {"unit", "http://qudt.org/vocab/unit#"},
          {"comp_spatial", "http://knowrob.org/kb/comp_spatial.owl#"},
          {"somkb", "http://somkb.org/ontology#"}};
}

std::optional<std::string> Prefixes::Expand(std::string_view prefix) const {
  std::shared_lock lock(mu_);
  auto it = map_.find(std::string(prefix));
  if (it == map_.end()) return std::nullopt;
  return it->second;
}

std::string Prefixes::ExpandIri(std::string_view text) const {
  const size_t colon = text.find(':');
  // "http://..." has a scheme, not a prefix.
  if (colon == std::string_view::npos || colon == 0 || colon + 1 >= text.size() ||
      text.compare(colon + 1, 2, "//") == 0)
    return std::string(text);
  auto ns = Expand(text.substr(0, colon));
  if (!ns) return std::string(text);
  return *ns + std::string(text.substr(colon + 1));
}

void Prefixes::Register(std::string prefix, std::string ns) {
  std::unique_lock lock(mu_);
  map_[std::move(prefix)] = std::move(ns);
}

std::optional<std::string> ResourceArg(CallContext& ctx, TermRef t) {
  if (t.IsVar()) return std::nullopt;
  if (t.IsAtom()) return std::string(t.AtomText());
  if (t.IsCompound() && t.Arity() == 2 && t.Name() == ":") {
    TermRef prefix = t.Arg(0);
    TermRef local = t.Arg(1);
    if (prefix.IsVar() || local.IsVar()) ctx.ThrowInstantiationError();
    if (!prefix.IsAtom()) ctx.ThrowTypeError("atom", prefix);
    auto ns = State(ctx).kb->prefixes().Expand(prefix.AtomText());
    if (!ns) ctx.ThrowExistenceError("rdf_prefix", prefix);
    return *ns + AtomicText(ctx, local);
  }
  // A literal where a resource is expected matches nothing, as in SWI's
  // rdf/3 (KnowRob's owl_has/3 tries inverse properties with a literal value).
  // No IRI holds a NUL byte, so this never names a term of the store.
  if (t.IsCompound() && t.Name() == "literal" && t.Arity() == 1) return std::string("\0literal", 8);
  ctx.ThrowTypeError("rdf_resource", t);
}

std::optional<TermId> ResourceId(CallContext& ctx, TermRef t, bool* unknown) {
  auto text = ResourceArg(ctx, t);
  if (!text) return std::nullopt;
  const store::Snapshot& snap = State(ctx).snap;
  std::optional<TermId> id;
  if (text->rfind("_:", 0) == 0) {
    id = snap.Lookup(store::TermView(store::TermKind::kBlank, std::string_view(*text).substr(2)));
  } else {
    id = snap.LookupIri(*text);
  }
  if (!id) {
    *unknown = true;
    return TermId{0};
  }
  return id;
}

TermRef ToProlog(CallContext& ctx, TermId id) {
  const store::TermView v = State(ctx).snap.Get(id);
  switch (v.kind) {
    case store::TermKind::kIri:
      return ctx.MakeAtom(v.value);
    case store::TermKind::kBlank:
      return ctx.MakeAtom("_:" + std::string(v.value));
    case store::TermKind::kLiteral:
      break;
  }
  TermRef inner;
  if (!v.language.empty()) {
    TermRef args[2] = {ctx.MakeAtom(v.language), ctx.MakeAtom(v.value)};
    inner = ctx.MakeCompound("lang", args);
  } else if ((v.datatype == kXsdString && !v.typed_string) || v.datatype.empty()) {
    inner = ctx.MakeAtom(v.value);
  } else {
    TermRef args[2] = {ctx.MakeAtom(v.datatype), ctx.MakeAtom(v.value)};
    inner = ctx.MakeCompound("type", args);
  }
  TermRef one[1] = {inner};
  return ctx.MakeCompound("literal", one);
}

std::optional<double> NumericSi(const QueryState& qs, TermId id) {
  const store::TermView v = qs.snap.Get(id);
  if (!v.is_literal()) return std::nullopt;
  std::optional<double> x = v.AsDouble();
  if (!x) x = LexicalNumber(v.value);
  if (!x) return std::nullopt;
  if (qs.derived->units.Find(v.datatype) != nullptr) {
    auto si = qs.derived->units.ToSi(*x, v.datatype);
    if (si.ok()) return *si;
  }
  return x;
}

void RegisterRdfBuiltins(engine::Engine& e) {
  e.RegisterNondet("rdf", 3, [](CallContext& c) { return Rdf(c, false); });
  e.RegisterNondet("rdf", 4, [](CallContext& c) { return Rdf(c, true); });
  e.RegisterNondet("rdf_has", 3, [](CallContext& c) { return Has(c, false); });
  e.RegisterNondet("owl_has", 3, [](CallContext& c) { return Has(c, true); });
  e.RegisterNondet("rdfs_subclass_of", 2, SubclassOf);
  e.RegisterNondet("owl_subclass_of", 2, SubclassOf);
  e.RegisterNondet("rdfs_individual_of", 2, IndividualOf);
  e.RegisterNondet("owl_individual_of", 2, IndividualOf);
  e.RegisterDet("rdf_assert", 3, [](CallContext& c) { return Assert(c, false); });
  e.RegisterDet("rdf_assert", 4, [](CallContext& c) { return Assert(c, true); });
  e.RegisterDet("rdf_retractall", 3, [](CallContext& c) { return RetractAll(c, false); });
  e.RegisterDet("rdf_retractall", 4, [](CallContext& c) { return RetractAll(c, true); });
  e.RegisterDet("rdf_update", 4, [](CallContext& c) { return Update(c, false); });
  e.RegisterDet("rdf_update", 5, [](CallContext& c) { return Update(c, true); });
  e.RegisterDet("rdf_register_prefix", 2, RegisterPrefix);
  e.RegisterDet("rdf_register_ns", 2, RegisterPrefix);
  e.RegisterDet("rdf_global_id", 2, GlobalId);
  e.RegisterNondet("somkb_computables", 2, Computable);
}

}  // namespace somkb::reason::internal
