// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/kb_backend.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <utility>

namespace somkb::server {

namespace {

using nlohmann::json;

class KbCursor : public AskCursor {
 public:
  KbCursor(std::unique_ptr<reason::Answers> answers, bool text)
      : answers_(std::move(answers)), text_(text) {}

  Result<bool> NextJson(std::string* out) override {
    reason::Solution sol;
    SOMKB_ASSIGN_OR_RETURN(bool more, answers_->Next(&sol));
    if (!more) return false;
    out->push_back('{');
    bool first = true;
    for (const auto& b : sol.bindings) {
      if (text_ && b.value.kind == reason::Value::Kind::kVariable) continue;
      if (!first) out->push_back(',');
      first = false;
      AppendJsonString(b.name, out);
      out->push_back(':');
      if (text_) {
        AppendJsonString(b.value.ToText(), out);
      } else {
        AppendValueJson(b.value, out);
      }
    }
    out->push_back('}');
    return true;
  }

  Result<bool> Next(Bindings* out) override {
    reason::Solution sol;
    SOMKB_ASSIGN_OR_RETURN(bool more, answers_->Next(&sol));
    if (!more) return false;
    out->reserve(sol.bindings.size());
    for (auto& b : sol.bindings) {
      if (text_) {
        // As swipl's top level and `somkb query`: unbound variables are not shown.
        if (b.value.kind == reason::Value::Kind::kVariable) continue;
        out->emplace_back(std::move(b.name), b.value.ToText());
      } else {
        out->emplace_back(std::move(b.name), ValueToJson(b.value));
      }
    }
    return true;
  }

 private:
  std::unique_ptr<reason::Answers> answers_;
  bool text_;
};

// Prefixed names are expanded with the KB's own prefix table, the one the
// rules' rdf predicates use: a tell stores what an ask of the same text finds.
Result<store::Term> ToTerm(const reason::KnowledgeBase& kb, const RdfNode& n) {
  switch (n.kind) {
    case RdfNode::Kind::kIri:
      if (n.text.rfind("_:", 0) == 0) return store::Term::Blank(n.text.substr(2));
      return store::Term::Iri(kb.ExpandIri(n.text));
    case RdfNode::Kind::kLiteral:
      if (!n.lang.empty()) return store::Term::LangLiteral(n.text, n.lang);
      return store::Term::Literal(n.text,
                                  n.datatype.empty() ? std::string() : kb.ExpandIri(n.datatype));
    case RdfNode::Kind::kAny:
      break;
  }
  return InvalidArgumentError("a wildcard (null) is only allowed in forget patterns");
}

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

json ValueToJson(const reason::Value& v) {
  using K = reason::Value::Kind;
  switch (v.kind) {
    case K::kAtom:
    case K::kString:
      return v.text;
    case K::kInteger:
      return v.integer;
    case K::kFloat:
      // JSON has no inf/nan: written as Prolog text ("inf"), as `somkb query` does.
      if (!std::isfinite(v.real)) return v.ToText();
      return v.real;
    case K::kVariable:
      return json{{"var", v.text}};
    case K::kTerm:
      return json{{"term", v.text}};
    case K::kList: {
      json a = json::array();
      for (const auto& e : v.args) a.push_back(ValueToJson(e));
      return a;
    }
    case K::kCompound: {
      // literal(type(T, V)) and literal(V): the RDF literal forms of semweb.
      if (v.text == "literal" && v.args.size() == 1) {
        const reason::Value& a = v.args[0];
        if (a.kind == K::kCompound && a.text == "type" && a.args.size() == 2)
          return json{{"literal", ValueToJson(a.args[1])}, {"type", ValueToJson(a.args[0])}};
        if (a.kind == K::kCompound && a.text == "lang" && a.args.size() == 2)
          return json{{"literal", ValueToJson(a.args[1])}, {"lang", ValueToJson(a.args[0])}};
        return json{{"literal", ValueToJson(a)}};
      }
      json args = json::array();
      for (const auto& e : v.args) args.push_back(ValueToJson(e));
      return json{{"functor", v.text}, {"args", std::move(args)}};
    }
  }
  return nullptr;
}

void AppendValueJson(const reason::Value& v, std::string* out) {
  using K = reason::Value::Kind;
  auto list = [&](const std::vector<reason::Value>& items) {
    out->push_back('[');
    for (size_t i = 0; i < items.size(); ++i) {
      if (i > 0) out->push_back(',');
      AppendValueJson(items[i], out);
    }
    out->push_back(']');
  };
  // Objects' keys in nlohmann's order (sorted), as ValueToJson's dump has them.
  switch (v.kind) {
    case K::kAtom:
    case K::kString:
      AppendJsonString(v.text, out);
      return;
    case K::kInteger:
      out->append(std::to_string(v.integer));
      return;
    case K::kFloat:
      if (!std::isfinite(v.real)) {
        AppendJsonString(v.ToText(), out);
      } else {
        out->append(json(v.real).dump());
      }
      return;
    case K::kVariable:
      out->append("{\"var\":");
      AppendJsonString(v.text, out);
      out->push_back('}');
      return;
    case K::kTerm:
      out->append("{\"term\":");
      AppendJsonString(v.text, out);
      out->push_back('}');
      return;
    case K::kList:
      list(v.args);
      return;
    case K::kCompound:
      break;
  }
  if (v.text == "literal" && v.args.size() == 1) {
    const reason::Value& a = v.args[0];
    if (a.kind == K::kCompound && a.text == "type" && a.args.size() == 2) {
      out->append("{\"literal\":");
      AppendValueJson(a.args[1], out);
      out->append(",\"type\":");
      AppendValueJson(a.args[0], out);
      out->push_back('}');
      return;
    }
    if (a.kind == K::kCompound && a.text == "lang" && a.args.size() == 2) {
      out->append("{\"lang\":");
      AppendValueJson(a.args[0], out);
      out->append(",\"literal\":");
      AppendValueJson(a.args[1], out);
      out->push_back('}');
      return;
    }
    out->append("{\"literal\":");
    AppendValueJson(a, out);
    out->push_back('}');
    return;
  }
  out->append("{\"args\":");
  list(v.args);
  out->append(",\"functor\":");
  AppendJsonString(v.text, out);
  out->push_back('}');
}

Result<std::unique_ptr<AskCursor>> KbBackend::Ask(const AskSpec& spec) {
  reason::AskOptions o;
  auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      spec.deadline - std::chrono::steady_clock::now());
  o.timeout = std::max(left, std::chrono::milliseconds(1));
  o.time = spec.time;
  o.cancel = spec.cancel;
  o.isolated = true;  // no ask changes the rules other clients see
  o.read_only = spec.read_only;
  o.file_access = spec.file_access;
  if (spec.max_inferences != 0) o.max_inferences = spec.max_inferences;
  if (spec.max_memory_bytes != 0) o.max_memory_bytes = spec.max_memory_bytes;
  SOMKB_ASSIGN_OR_RETURN(std::unique_ptr<reason::Answers> answers, kb_->Ask(spec.query, o));
  return std::unique_ptr<AskCursor>(
      std::make_unique<KbCursor>(std::move(answers), spec.text_format));
}

Result<WriteResult> KbBackend::Tell(const TellRequest& r) {
  if (r.clauses) {
    SOMKB_RETURN_IF_ERROR(kb_->TellClauses(*r.clauses, r.name));
    return WriteResult{1, json{{"source", r.name}}};
  }
  std::vector<reason::Triple> triples;
  triples.reserve(r.triples.size());
  for (size_t i = 0; i < r.triples.size(); ++i) {
    const RdfTriple& t = r.triples[i];
    auto s = ToTerm(*kb_, t.subject), p = ToTerm(*kb_, t.predicate), o = ToTerm(*kb_, t.object);
    for (auto* x : {&s, &p, &o})
      if (!x->ok()) return x->status().WithContext("triples[" + std::to_string(i) + "]");
    triples.push_back({std::move(s).value(), std::move(p).value(), std::move(o).value()});
  }
  SOMKB_RETURN_IF_ERROR(kb_->Tell(triples, r.graph));
  return WriteResult{triples.size(), json::object()};
}

Result<WriteResult> KbBackend::Forget(const ForgetRequest& r) {
  uint64_t removed = 0;
  for (size_t i = 0; i < r.patterns.size(); ++i) {
    const RdfTriple& t = r.patterns[i];
    std::optional<store::Term> s, p, o;
    auto fill = [&](const RdfNode& n, std::optional<store::Term>* out) -> Status {
      if (n.kind == RdfNode::Kind::kAny) return Status::Ok();
      SOMKB_ASSIGN_OR_RETURN(*out, ToTerm(*kb_, n));
      return Status::Ok();
    };
    SOMKB_RETURN_IF_ERROR(fill(t.subject, &s));
    SOMKB_RETURN_IF_ERROR(fill(t.predicate, &p));
    SOMKB_RETURN_IF_ERROR(fill(t.object, &o));
    SOMKB_ASSIGN_OR_RETURN(uint64_t n, kb_->Forget(s, p, o, r.graph.value_or("")));
    removed += n;
  }
  return WriteResult{removed, json::object()};
}

Result<WriteResult> KbBackend::Perceive(const PerceiveRequest& r) {
  SOMKB_ASSIGN_OR_RETURN(std::string iri,
                         kb_->Perceive(kb_->ExpandIri(r.object), r.pose, r.time.value_or(Now())));
  return WriteResult{1, json{{"perception", iri}}};
}

Result<WriteResult> KbBackend::Load(const LoadRequest& r) {
  SOMKB_ASSIGN_OR_RETURN(reason::LoadSummary s, kb_->Load(r.path, r.graph));
  if (s.kind == "rules") return WriteResult{s.clauses, json{{"kind", "rules"}}};
  return WriteResult{
      s.rdf.triples_added,
      json{{"kind", s.kind}, {"read", s.rdf.triples_read}, {"skipped", s.rdf.skipped.size()}}};
}

Result<WriteResult> KbBackend::Import(const ImportRequest& r) {
  if (!importer_) return Backend::Import(r);
  return importer_(*kb_, r);
}

Result<json> KbBackend::Stats() {
  reason::KbStats s = kb_->Stats();
  json graphs = json::object();
  for (const auto& [g, n] : s.store.per_graph) graphs[g] = n;
  return json{{"quads", s.store.quads},
              {"terms", s.store.terms},
              {"graphs", graphs},
              {"rule_sources", s.rule_sources},
              {"perceptions", s.perceptions},
              {"perceived_objects", s.perceived_objects},
              {"file_bytes", s.store.file_bytes},
              {"memory_bytes", s.store.memory_bytes}};
}

}  // namespace somkb::server
