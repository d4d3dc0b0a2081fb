// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/knowledge_base.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>
#include <streambuf>
#include <tuple>
#include <utility>

#include "reason/bundled.h"
#include "reason/kb_internal.h"
#include "somkb/reason/extension.h"
#include "somkb/som/vocabulary.h"

namespace somkb::reason {
namespace {

using internal::Derived;
using internal::QueryState;

constexpr std::string_view kMetaOntology = "reason.ontology_loaded";

// The extension registry (extension.h).
std::mutex& ExtensionMutex() {
  static std::mutex mu;
  return mu;
}
std::vector<Extension>& Extensions() {
  static std::vector<Extension> extensions;
  return extensions;
}

// Forwards what a query writes to AskOptions::output (or drops it).
class FunctionBuf : public std::streambuf {
 public:
  explicit FunctionBuf(std::function<void(std::string_view)> fn) : fn_(std::move(fn)) {}

 protected:
  int overflow(int c) override {
    if (c != EOF) {
      const char ch = static_cast<char>(c);
      if (fn_) fn_(std::string_view(&ch, 1));
    }
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (fn_) fn_(std::string_view(s, static_cast<size_t>(n)));
    return n;
  }

 private:
  std::function<void(std::string_view)> fn_;
};

Value ToValueAt(engine::TermRef t, int depth);

// A term as a tree of Values; the part nested past Value::kMaxDepth as its
// text (kTerm), so that detaching an answer never exhausts the stack. The
// caller makes cyclic terms finite first (OwnedTerm::Finite).
Value ToValue(engine::TermRef t) { return ToValueAt(t, 0); }

Value ToValueAt(engine::TermRef t, int depth) {
  Value v;
  if (depth > Value::kMaxDepth) {
    v.kind = Value::Kind::kTerm;
    v.text = t.ToString();
    return v;
  }
  switch (t.kind()) {
    case engine::TermKind::kVariable:
      v.kind = Value::Kind::kVariable;
      v.text = t.ToString();
      return v;
    case engine::TermKind::kAtom:
      v.kind = t.IsNil() ? Value::Kind::kList : Value::Kind::kAtom;
      if (!t.IsNil()) v.text = std::string(t.AtomText());
      return v;
    case engine::TermKind::kInteger:
      v.kind = Value::Kind::kInteger;
      v.integer = t.IntValue();
      return v;
    case engine::TermKind::kFloat:
      v.kind = Value::Kind::kFloat;
      v.real = t.FloatValue();
      return v;
    case engine::TermKind::kString:
      v.kind = Value::Kind::kString;
      v.text = t.StringValue();
      return v;
    case engine::TermKind::kCompound:
      break;
  }
  if (t.IsListCell()) {
    // Walk the list iteratively: answers can hold very long lists.
    engine::TermRef cur = t;
    std::vector<Value> items;
    while (cur.IsListCell()) {
      items.push_back(ToValueAt(cur.Arg(0), depth + 1));
      cur = cur.Arg(1);
    }
    if (cur.IsNil()) {
      v.kind = Value::Kind::kList;
      v.args = std::move(items);
      return v;
    }
    // A partial list: '[|]'(H, T) nested, as swipl writes [a|T].
    Value tail = ToValueAt(cur, depth + 1);
    for (auto it = items.rbegin(); it != items.rend(); ++it) {
      Value cell;
      cell.kind = Value::Kind::kCompound;
      cell.text = "[|]";
      cell.args = {std::move(*it), std::move(tail)};
      tail = std::move(cell);
    }
    return tail;
  }
  v.kind = Value::Kind::kCompound;
  v.text = std::string(t.Name());
  for (uint32_t i = 0; i < t.Arity(); ++i) v.args.push_back(ToValueAt(t.Arg(i), depth + 1));
  return v;
}

Status MapQueryError(const Status& s) {
  // The engine reports uncaught Prolog errors as kInvalidArgument; the facade
  // keeps kInvalidArgument for syntax errors in the goal text.
  if (s.code() == StatusCode::kInvalidArgument) {
    return Status(StatusCode::kFailedPrecondition, s.message());
  }
  return s;
}

class AnswersImpl : public Answers {
 public:
  AnswersImpl(engine::Query q,
              std::shared_ptr<QueryState> state,
              std::unique_ptr<FunctionBuf> buf,
              std::unique_ptr<std::ostream> out,
              size_t limit)
      : state_(std::move(state)),
        buf_(std::move(buf)),
        out_(std::move(out)),
        query_(std::move(q)),
        limit_(limit) {}

  Result<bool> Next(Solution* out) override {
    if (done_ || (limit_ != 0 && count_ >= limit_)) return false;
    Result<bool> more = query_.Next();
    if (!more.ok()) {
      done_ = true;
      return MapQueryError(more.status());
    }
    if (!*more) {
      done_ = true;
      return false;
    }
    ++count_;
    out->bindings.clear();
    const auto& names = query_.variable_names();
    for (size_t i = 0; i < names.size(); ++i) {
      engine::TermRef value = query_.value(i);
      if (!value.IsAcyclic()) {
        // X = f(X): ToValue would walk it forever; answer its finite
        // @(S_1, [S_1 = f(S_1)]) form instead (issue 13).
        engine::OwnedTerm finite = engine::OwnedTerm::Finite(value);
        out->bindings.push_back({names[i], ToValue(finite.ref())});
        continue;
      }
      out->bindings.push_back({names[i], ToValue(value)});
    }
    if (out_) out_->flush();
    return true;
  }

  const std::vector<std::string>& variables() const override { return query_.variable_names(); }

 private:
  std::shared_ptr<QueryState> state_;
  std::unique_ptr<FunctionBuf> buf_;
  std::unique_ptr<std::ostream> out_;
  engine::Query query_;
  size_t limit_;
  size_t count_ = 0;
  bool done_ = false;
};

class KnowledgeBaseImpl final : public KnowledgeBase, public internal::KbImpl {
 public:
  Status Init(std::unique_ptr<store::TripleStore> st, const KbOptions& options) {
    store_ = std::move(st);
    SOMKB_ASSIGN_OR_RETURN(engine_, engine::Engine::Create());
    internal::RegisterRdfBuiltins(*engine_);
    internal::RegisterSemwebBuiltins(*engine_);
    internal::RegisterSpatialBuiltins(*engine_);
    std::vector<Extension> extensions;
    {
      std::lock_guard<std::mutex> lock(ExtensionMutex());
      extensions = Extensions();
    }
    for (const Extension& ext : extensions) {
      if (!ext.register_builtins) continue;
      Status st2 = ext.register_builtins(*engine_);
      if (!st2.ok()) {
        return Status(st2.code(), "extension '" + ext.name +
                                      "' failed to register its builtins: " + st2.message());
      }
    }
    if (options.load_ontology) SOMKB_RETURN_IF_ERROR(LoadBundledOntology());
    if (options.consult_rules) {
      for (const auto& file : internal::BundledRules()) {
        std::vector<engine::Diagnostic> diags;
        Status st2 = ConsultLocked(file.text, file.name, &diags);
        if (!st2.ok()) {
          return InternalError("bundled rules " + std::string(file.name) + " do not load: " +
                               st2.message() + "; this is a bug, please report it");
        }
      }
      for (const Extension& ext : extensions) {
        for (const RuleFile& file : ext.rule_files) {
          Status st2 = ConsultLocked(file.text, file.name);
          if (!st2.ok()) {
            return InvalidArgumentError("rule file " + file.name + " of extension '" + ext.name +
                                        "' does not load: " + st2.message() +
                                        "; fix the extension's rules");
          }
        }
      }
      const store::Snapshot snap = store_->GetSnapshot();
      for (const std::string& name : snap.RuleSourceNames()) {
        std::optional<std::string> text = snap.RuleSource(name);
        if (!text) continue;
        Status st2 = ConsultLocked(*text, name);
        if (!st2.ok()) {
          return InvalidArgumentError("rule source '" + name +
                                      "' stored in the KB does not load: " + st2.message() +
                                      "; fix it and load it again");
        }
      }
    }
    return Status::Ok();
  }

  // Consults into the engine with directives able to use the RDF predicates.
  Status ConsultLocked(std::string_view text,
                       std::string_view name,
                       std::vector<engine::Diagnostic>* diags = nullptr) {
    internal::ConsultScope scope(this);
    return engine_->ConsultText(text, name, diags);
  }

  // --- KnowledgeBase -------------------------------------------------------

  Result<std::unique_ptr<Answers>> Ask(std::string_view goal,
                                       const AskOptions& options) const override {
    auto state = std::make_shared<QueryState>();
    state->kb = const_cast<KnowledgeBaseImpl*>(this);
    std::tie(state->snap, state->derived) = ViewForAsk();
    state->now = options.time.value_or(
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
    state->semantics = options.semantics;
    auto buf = std::make_unique<FunctionBuf>(options.output);
    auto out = std::make_unique<std::ostream>(buf.get());
    engine::QueryOptions qo;
    qo.limits.max_inferences = options.max_inferences;
    qo.limits.timeout = options.timeout;
    qo.limits.max_memory_bytes = options.max_memory_bytes;
    qo.limits.cancel = options.cancel;
    qo.isolated = options.isolated;
    state->isolated = options.isolated;
    state->read_only = options.read_only;
    state->file_access = options.file_access;
    qo.file_access = options.file_access;
    qo.user_context = state;
    qo.output = out.get();
    std::string text = StripFinalDot(goal);
    Result<engine::Query> q = engine_->StartQuery(text, std::move(qo));
    if (!q.ok()) return q.status();
    return std::unique_ptr<Answers>(std::make_unique<AnswersImpl>(
        std::move(q).value(), std::move(state), std::move(buf), std::move(out), options.limit));
  }

  Status Tell(const std::vector<Triple>& triples, std::string_view graph) override {
    store::WriteBatch batch;
    const store::Term g = store::Term::Iri(GraphOrDefault(graph));
    for (size_t i = 0; i < triples.size(); ++i) {
      const Triple& t = triples[i];
      if (t.s.is_literal()) {
        return InvalidArgumentError("triple " + std::to_string(i + 1) +
                                    ": the subject is a literal; use an IRI or blank node");
      }
      if (!t.p.is_iri()) {
        return InvalidArgumentError("triple " + std::to_string(i + 1) +
                                    ": the predicate must be an IRI");
      }
      batch.Add(t.s, t.p, t.o, g);
    }
    return CommitBatch(batch);
  }

  Status TellRdf(std::string_view text, std::string_view graph) override {
    store::WriteBatch batch;
    store::LoadOptions lo;
    lo.graph = GraphOrDefault(graph);
    lo.format = store::RdfFormat::kTurtle;
    Result<store::LoadReport> r = store::ParseRdfString(text, "<told>", lo, &batch);
    if (!r.ok()) return r.status();
    return CommitBatch(batch);
  }

  Status Tell(const som::Changes& changes) override {
    std::unique_lock<std::mutex> lock(write_mu_);
    store::WriteBatch batch;
    internal::AddChanges(changes, store_->GetLatestSnapshot(), &batch);
    return CommitAndPublish(batch, lock);
  }

  Status Record(const std::function<Status(som::Writer&)>& write) override {
    std::unique_lock<std::mutex> lock(write_mu_);
    const store::Snapshot snap = store_->GetLatestSnapshot();
    internal::SnapshotKbView view(snap);
    som::Writer writer(view);
    SOMKB_RETURN_IF_ERROR(write(writer));
    const som::Changes changes = writer.Take();
    if (changes.empty()) return Status::Ok();
    store::WriteBatch batch;
    internal::AddChanges(changes, snap, &batch);
    return CommitAndPublish(batch, lock);
  }

  Status TellClauses(std::string_view text, std::string_view name) override {
    std::unique_lock<std::mutex> lock(write_mu_);
    SOMKB_RETURN_IF_ERROR(CheckSyntax(text, name));
    // Persist only what consulted cleanly: a stored source whose directive
    // throws would make every later Open() of this KB fail.
    SOMKB_RETURN_IF_ERROR(ConsultLocked(text, name));
    store::WriteBatch batch;
    batch.PutRuleSource(std::string(name), std::string(text));
    return CommitAndPublish(batch, lock);
  }

  Status Consult(std::string_view text, std::string_view name) override {
    std::lock_guard<std::mutex> lock(write_mu_);
    SOMKB_RETURN_IF_ERROR(CheckSyntax(text, name));
    return ConsultLocked(text, name);
  }

  Result<std::uint64_t> Forget(const std::optional<store::Term>& s,
                               const std::optional<store::Term>& p,
                               const std::optional<store::Term>& o,
                               std::string_view graph) override {
    std::unique_lock<std::mutex> lock(write_mu_);
    const store::Snapshot snap = store_->GetLatestSnapshot();
    store::QuadPattern pat;
    auto bind = [&](const std::optional<store::Term>& t, store::TermId* field) {
      if (!t) return true;
      auto id = snap.Lookup(*t);
      if (!id) return false;
      *field = *id;
      return true;
    };
    if (!bind(s, &pat.s) || !bind(p, &pat.p) || !bind(o, &pat.o)) return std::uint64_t{0};
    if (!graph.empty()) {
      auto g = snap.LookupIri(graph);
      if (!g) return std::uint64_t{0};
      pat.g = *g;
    }
    store::WriteBatch batch;
    std::uint64_t n = 0;
    snap.Scan(pat, [&](const store::Quad& q) {
      batch.Remove(q);
      ++n;
      return true;
    });
    if (n > 0) SOMKB_RETURN_IF_ERROR(CommitAndPublish(batch, lock));
    return n;
  }

  Result<std::string> Perceive(std::string_view object,
                               const std::array<double, 16>& pose,
                               double time) override {
    return PerceiveImpl(object, pose, time);
  }

  Result<LoadSummary> Load(const std::filesystem::path& path, std::string_view graph) override {
    LoadSummary summary;
    if (path.extension() == ".pl") {
      std::ifstream in(path, std::ios::binary);
      if (!in) {
        return NotFoundError("cannot read " + path.string() + "; check the path and permissions");
      }
      std::stringstream ss;
      ss << in.rdbuf();
      summary.kind = "rules";
      SOMKB_RETURN_IF_ERROR(TellClauses(ss.str(), path.filename().string()));
      return summary;
    }
    std::lock_guard<std::mutex> lock(write_mu_);
    store::LoadOptions lo;
    lo.graph = GraphOrDefault(graph);
    PublishingScope scope(this);
    SOMKB_ASSIGN_OR_RETURN(summary.rdf, store::LoadRdfFile(store_.get(), path, lo));
    Publish();
    summary.kind = "rdf";
    return summary;
  }

  KbStats Stats() const override {
    KbStats s;
    s.store = store_->Stats();
    const store::Snapshot snap = store_->GetSnapshot();
    s.rule_sources = snap.RuleSourceNames().size();
    const auto& p = DerivedFor(snap)->perceptions();
    s.perceptions = p.timeline.perception_count();
    s.perceived_objects = p.timeline.object_count();
    return s;
  }

  store::TripleStore& store() override { return *store_; }
  std::string ExpandIri(std::string_view text) const override { return prefixes_.ExpandIri(text); }

  // --- internal::KbImpl ----------------------------------------------------

  store::TripleStore& store_ref() override { return *store_; }
  internal::Prefixes& prefixes() override { return prefixes_; }
  internal::SpatialAtoms& spatial_atoms() override { return spatial_atoms_; }

  std::shared_ptr<const Derived> DerivedFor(const store::Snapshot& snap) const override {
    std::shared_ptr<const Derived> base;
    {
      std::lock_guard<std::mutex> lock(derived_mu_);
      if (derived_ && derived_->version() == snap.version()) return derived_;
      base = derived_;
    }
    // The next version is made from the current one and the commit between
    // them, sharing everything the commit did not touch; outside the lock,
    // so that asks on the current version never wait for it.
    std::shared_ptr<const Derived> d;
    if (base && base->version() < snap.version()) d = Derived::Next(*base, snap);
    if (!d) d = std::make_shared<const Derived>(snap);
    std::lock_guard<std::mutex> lock(derived_mu_);
    if (derived_ && derived_->version() == snap.version()) return derived_;
    // Keep the newest: an old snapshot's query gets its own, uncached.
    if (!derived_ || derived_->version() < snap.version()) derived_ = d;
    return d;
  }

  // The snapshot and derived state an ask starts from: the newest, or while a
  // write is committing and publishing (it has not returned, so its tell
  // need not be seen yet) the version before it, which is ready.
  std::pair<store::Snapshot, std::shared_ptr<const Derived>> ViewForAsk() const {
    store::Snapshot snap = store_->GetSnapshot();
    {
      std::lock_guard<std::mutex> lock(derived_mu_);
      if (derived_ && derived_->version() == snap.version()) return {snap, derived_};
      if (derived_ && publishing_.load() > 0 && derived_->version() < snap.version()) {
        return {derived_->snapshot(), derived_};
      }
      // A write published a newer version since the snapshot was taken: the
      // ask starts from that one (DerivedFor would build the older version
      // from scratch, as it is no step forward from the newest).
      if (derived_ && derived_->version() > snap.version()) {
        return {derived_->snapshot(), derived_};
      }
    }
    auto d = DerivedFor(snap);
    return {std::move(snap), std::move(d)};
  }

  Status CommitBatch(const store::WriteBatch& batch) override {
    std::unique_lock<std::mutex> lock(write_mu_);
    return CommitAndPublish(batch, lock);
  }

  Result<std::string> PerceiveImpl(std::string_view object,
                                   const std::array<double, 16>& pose,
                                   double time) override {
    std::string perception;
    SOMKB_RETURN_IF_ERROR(Record([&](som::Writer& w) -> Status {
      SOMKB_ASSIGN_OR_RETURN(perception, w.Perception(object, pose, time));
      return Status::Ok();
    }));
    return perception;
  }

 private:
  // Commits and brings the derived state up to the new version before
  // returning, so the next ask finds it ready.
  Status CommitAndPublish(const store::WriteBatch& batch) {
    PublishingScope scope(this);
    SOMKB_RETURN_IF_ERROR(store_->Commit(batch));
    Publish();
    return Status::Ok();
  }
  // The same for a batch computed under write_mu_ (held by `lock`) from
  // GetLatestSnapshot(): staged under it, then the lock is released while the
  // commit waits for its sync, so that concurrent writes stage behind it and
  // share that sync (group commit).
  Status CommitAndPublish(const store::WriteBatch& batch, std::unique_lock<std::mutex>& lock) {
    PublishingScope scope(this);
    SOMKB_ASSIGN_OR_RETURN(std::uint64_t ticket, store_->Stage(batch));
    lock.unlock();
    SOMKB_RETURN_IF_ERROR(store_->AwaitDurable(ticket));
    Publish();
    return Status::Ok();
  }
  // Marks a commit and its publication in progress (see ViewForAsk).
  struct PublishingScope {
    explicit PublishingScope(KnowledgeBaseImpl* owner) : kb(owner) { ++kb->publishing_; }
    ~PublishingScope() { --kb->publishing_; }
    KnowledgeBaseImpl* kb;
  };
  // Writers that synced together publish one after the other: the first
  // steps the derived state over all their commits, the others find their
  // version done instead of making the same step at once (on two cores, ten
  // tellers' duplicate steps delayed every ack).
  void Publish() {
    std::lock_guard<std::mutex> step(publish_mu_);
    (void)DerivedFor(store_->GetSnapshot());
  }

  static std::string StripFinalDot(std::string_view goal) {
    std::string g(goal);
    while (!g.empty() && std::isspace(static_cast<unsigned char>(g.back()))) g.pop_back();
    if (!g.empty() && g.back() == '.' && (g.size() < 2 || g[g.size() - 2] != '.')) g.pop_back();
    return g;
  }

  static std::string GraphOrDefault(std::string_view graph) {
    if (graph.empty() || graph == "A") return std::string(store::kAssertionGraph);
    if (graph == "T") return std::string(store::kTerminologyGraph);
    if (graph == "S") return std::string(store::kSpatialGraph);
    return std::string(graph);
  }

  // Consults the text into a scratch engine: reports syntax errors with their
  // line and column without touching this KB's program.
  Status CheckSyntax(std::string_view text, std::string_view name) const {
    return CheckRuleSyntax(text, name);
  }

  Status LoadBundledOntology() {
    const store::Snapshot snap = store_->GetSnapshot();
    if (snap.Meta(std::string(kMetaOntology)).has_value()) return Status::Ok();
    store::WriteBatch batch;
    store::LoadOptions lo;
    lo.graph = std::string(store::kTerminologyGraph);
    lo.format = store::RdfFormat::kTurtle;
    for (const auto& file : internal::BundledOntology()) {
      Result<store::LoadReport> r = store::ParseRdfString(file.text, file.name, lo, &batch);
      if (!r.ok()) {
        return InternalError("bundled ontology " + std::string(file.name) + " does not parse: " +
                             r.status().message() + "; this is a bug, please report it");
      }
    }
    batch.PutMeta(std::string(kMetaOntology), "1");
    return CommitAndPublish(batch);
  }

  std::unique_ptr<store::TripleStore> store_;
  std::unique_ptr<engine::Engine> engine_;
  internal::Prefixes prefixes_;
  internal::SpatialAtoms spatial_atoms_;
  mutable std::mutex derived_mu_;
  mutable std::shared_ptr<const Derived> derived_;
  std::atomic<int> publishing_{0};
  std::mutex publish_mu_;  // one Publish() step at a time (see there)
  std::mutex write_mu_;
};

}  // namespace

Status RegisterExtension(Extension extension) {
  if (extension.name.empty()) {
    return InvalidArgumentError("RegisterExtension: the extension has no name; name it");
  }
  std::lock_guard<std::mutex> lock(ExtensionMutex());
  for (const Extension& e : Extensions()) {
    if (e.name == extension.name) {
      return AlreadyExistsError("extension '" + extension.name +
                                "' is already registered; register each module once");
    }
  }
  Extensions().push_back(std::move(extension));
  return Status::Ok();
}

Status UnregisterExtension(std::string_view name) {
  std::lock_guard<std::mutex> lock(ExtensionMutex());
  auto& list = Extensions();
  auto it =
      std::find_if(list.begin(), list.end(), [&](const Extension& e) { return e.name == name; });
  if (it == list.end()) {
    return NotFoundError("extension '" + std::string(name) + "' is not registered");
  }
  list.erase(it);
  return Status::Ok();
}

std::vector<std::string> RegisteredExtensions() {
  std::lock_guard<std::mutex> lock(ExtensionMutex());
  std::vector<std::string> names;
  for (const Extension& e : Extensions()) names.push_back(e.name);
  return names;
}

KbAccess& Access(engine::CallContext& ctx) { return internal::State(ctx); }

namespace internal {

Status QueryState::Record(const std::function<Status(som::Writer&)>& write) {
  if (read_only)
    return PermissionDeniedError("this ask is read-only: the KB cannot be changed from it");
  SOMKB_RETURN_IF_ERROR(kb->Record(write));
  Refresh();
  return Status::Ok();
}

bool SnapshotKbView::Exists(std::string_view iri) const { return snap_.LookupIri(iri).has_value(); }

std::vector<som::PerceptionRef> SnapshotKbView::PerceptionsOf(std::string_view object) const {
  std::vector<som::PerceptionRef> out;
  auto obj = snap_.LookupIri(object);
  auto acted = snap_.LookupIri(som::vocab::kObjectActedOn);
  auto start = snap_.LookupIri(som::vocab::kStartTime);
  if (!obj || !acted || !start) return out;
  auto previous = snap_.LookupIri(som::vocab::kPreviousDetectionOfObject);
  // Only this object's perceptions are read, not the whole timeline.
  snap_.Scan(store::QuadPattern{.p = *acted, .o = *obj}, [&](const store::Quad& q) {
    std::optional<double> secs;
    snap_.Scan(store::QuadPattern{.s = q.s, .p = *start}, [&](const store::Quad& t) {
      store::TermView v = snap_.Get(t.o);
      secs = v.is_literal() ? v.AsDouble() : som::vocab::SecondsOfTimePoint(v.value);
      return false;
    });
    if (!secs) return true;
    som::PerceptionRef ref;
    ref.iri = std::string(snap_.Get(q.s).value);
    ref.time = *secs;
    if (previous) {
      snap_.Scan(store::QuadPattern{.s = q.s, .p = *previous}, [&](const store::Quad& pq) {
        ref.previous = std::string(snap_.Get(pq.o).value);
        return false;
      });
    }
    out.push_back(std::move(ref));
    return true;
  });
  return out;
}

std::vector<std::string> SnapshotKbView::LatestDetections(std::string_view object) const {
  std::vector<std::string> out;
  auto obj = snap_.LookupIri(object);
  auto latest = snap_.LookupIri(som::vocab::kLatestDetectionOfObject);
  if (!obj || !latest) return out;
  snap_.Scan(store::QuadPattern{.s = *obj, .p = *latest}, [&](const store::Quad& q) {
    out.emplace_back(snap_.Get(q.o).value);
    return true;
  });
  return out;
}

std::string_view GraphIri(som::Graph graph) {
  return graph == som::Graph::kSpatial ? store::kSpatialGraph : store::kAssertionGraph;
}

void AddChanges(const som::Changes& changes,
                const store::Snapshot& snap,
                store::WriteBatch* batch) {
  const store::Term a = store::Term::Iri(std::string(store::kAssertionGraph));
  const store::Term s = store::Term::Iri(std::string(store::kSpatialGraph));
  // A removal removes the statement from whichever graph holds it: a map
  // loaded from a file states its detection chain in A, the writer in S.
  for (const som::Statement& st : changes.remove) {
    auto sid = snap.Lookup(st.s), pid = snap.Lookup(st.p), oid = snap.Lookup(st.o);
    if (!sid || !pid || !oid) continue;
    snap.Scan(store::QuadPattern{.s = *sid, .p = *pid, .o = *oid}, [&](const store::Quad& q) {
      batch->Remove(q);
      return true;
    });
  }
  for (const som::Statement& st : changes.add) {
    batch->Add(st.s, st.p, st.o, st.graph == som::Graph::kSpatial ? s : a);
  }
}

}  // namespace internal

Status CheckRuleSyntax(std::string_view text, std::string_view name) {
  engine::EngineOptions eo;
  eo.load_library = false;
  auto scratch = engine::Engine::Create(eo);
  if (!scratch.ok()) return scratch.status();
  std::vector<engine::Diagnostic> diags;
  (void)(*scratch)->ConsultText(text, name, &diags);
  std::string errors;
  for (const auto& d : diags) {
    if (d.severity != engine::Diagnostic::Severity::kError) continue;
    if (d.message.find("syntax") == std::string::npos) continue;  // directives may fail here
    if (!errors.empty()) errors += "\n";
    errors += d.ToString();
  }
  if (!errors.empty()) {
    return InvalidArgumentError(errors + "\nfix the clauses and load them again");
  }
  return Status::Ok();
}

Result<std::unique_ptr<KnowledgeBase>> KnowledgeBase::Open(const std::filesystem::path& path,
                                                           const KbOptions& options) {
  SOMKB_ASSIGN_OR_RETURN(auto st, store::TripleStore::Open(path, options.store));
  auto kb = std::make_unique<KnowledgeBaseImpl>();
  SOMKB_RETURN_IF_ERROR(kb->Init(std::move(st), options).WithContext(path.string()));
  return std::unique_ptr<KnowledgeBase>(std::move(kb));
}

Result<std::unique_ptr<KnowledgeBase>> KnowledgeBase::OpenMemory(const KbOptions& options) {
  auto kb = std::make_unique<KnowledgeBaseImpl>();
  SOMKB_RETURN_IF_ERROR(kb->Init(store::TripleStore::OpenMemory(options.store), options));
  return std::unique_ptr<KnowledgeBase>(std::move(kb));
}

Result<std::vector<Solution>> KnowledgeBase::AskAll(std::string_view goal,
                                                    const AskOptions& options) const {
  SOMKB_ASSIGN_OR_RETURN(auto answers, Ask(goal, options));
  std::vector<Solution> out;
  while (true) {
    Solution s;
    SOMKB_ASSIGN_OR_RETURN(bool more, answers->Next(&s));
    if (!more) break;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace somkb::reason
