// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/triple_store.h"

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <unordered_map>

#include "store/dictionary.h"
#include "store/index.h"
#include "store/sqlite_backend.h"

namespace somkb::store {
namespace internal {

struct QuadHash {
  std::size_t operator()(const Quad& q) const {
    std::uint64_t h = (static_cast<std::uint64_t>(q.s) << 32 | q.p) * 0x9E3779B97F4A7C15ull;
    h ^=
        (static_cast<std::uint64_t>(q.o) << 32 | q.g) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};

bool ByGraphSpo(const Quad& x, const Quad& y) {
  if (x.g != y.g) return x.g < y.g;
  if (x.s != y.s) return x.s < y.s;
  if (x.p != y.p) return x.p < y.p;
  return x.o < y.o;
}

// Gives `next` (about to be published after `prev`) the deltas published
// before its own, newest first, up to Snapshot::kKeptDeltas: just the change
// bodies, which point at nothing, so that no state keeps more than that many.
void ChainDeltas(const std::shared_ptr<const SnapshotState>& prev, SnapshotState* next) {
  next->earlier.clear();
  if (!next->delta || !prev || !prev->delta) return;
  next->earlier.reserve(std::min(prev->earlier.size() + 1, Snapshot::kKeptDeltas));
  next->earlier.push_back(prev->delta);
  for (const auto& e : prev->earlier) {
    if (next->earlier.size() >= Snapshot::kKeptDeltas) break;
    next->earlier.push_back(e);
  }
}

class StoreImpl {
 public:
  StoreImpl(const StoreOptions& options, std::filesystem::path path)
      : options_(options), path_(std::move(path)), dict_(std::make_shared<Dictionary>()) {
    auto st = std::make_shared<SnapshotState>();
    st->dict = dict_;
    st->rules = std::make_shared<const std::map<std::string, std::string>>();
    st->meta = std::make_shared<const std::map<std::string, std::string>>();
    current_ = st;
    staged_ = std::move(st);
  }

  Status LoadFrom(std::unique_ptr<SqliteBackend> backend) {
    LoadedData data;
    SOMKB_RETURN_IF_ERROR(backend->Load(dict_.get(), &data));
    auto st = std::make_shared<SnapshotState>();
    st->dict = dict_;
    for (auto& [g, keys] : data.graphs) {
      auto gi = std::make_shared<GraphIndex>();
      gi->graph = g;
      gi->count = keys.size();
      st->size += keys.size();
      gi->segments.push_back(BuildSegment(std::move(keys), {}));
      st->graphs.push_back(std::move(gi));
    }
    st->rules = std::make_shared<const std::map<std::string, std::string>>(std::move(data.rules));
    st->meta = std::make_shared<const std::map<std::string, std::string>>(std::move(data.meta));
    st->version = data.version;
    st->term_count = dict_->size();
    persisted_terms_ = dict_->size();
    staged_terms_ = persisted_terms_;
    backend_ = std::move(backend);
    current_ = st;
    staged_ = std::move(st);
    return Status::Ok();
  }

  std::shared_ptr<const SnapshotState> Current() const {
    std::lock_guard<std::mutex> lock(snap_mu_);
    return current_;
  }
  std::shared_ptr<const SnapshotState> Staged() const {
    std::lock_guard<std::mutex> lock(snap_mu_);
    return staged_;
  }

  Result<std::uint64_t> Stage(const WriteBatch& batch);
  Status AwaitDurable(std::uint64_t ticket);
  StoreStats Stats() const;

  const StoreOptions options_;
  const std::filesystem::path path_;
  std::shared_ptr<Dictionary> dict_;
  std::unique_ptr<SqliteBackend> backend_;

 private:
  Status Resolve(const WriteBatch& batch,
                 const std::vector<TermId>& local,
                 WriteBatch::Ref ref,
                 const char* field,
                 std::size_t op,
                 TermId* out) const;

  // A commit applied in memory (staged_) whose sync has not yet run.
  struct Pending {
    std::uint64_t ticket = 0;
    std::shared_ptr<const SnapshotState> state;  // the store after it
    std::shared_ptr<const CommitDelta> changes;  // what it adds and removes
    std::vector<WriteBatch::RuleOp> rules;
    std::vector<std::pair<std::string, std::string>> meta;
    TermId first_new_term = 0, last_term = 0;
  };
  void Publish(const std::vector<Pending>& group);

  // guards current_ and staged_ (held only for a pointer copy/swap)
  mutable std::mutex snap_mu_;
  std::shared_ptr<const SnapshotState> current_;  // durable: what readers see
  std::shared_ptr<const SnapshotState> staged_;   // current_ + unsynced_

  std::mutex commit_mu_;  // one Stage at a time; guards the fields below
  std::vector<Pending> unsynced_;
  std::uint64_t next_ticket_ = 0;
  TermId staged_terms_ = 0;  // dictionary ids <= this are on disk or in unsynced_

  // Group commit: one thread at a time (the leader) writes every unsynced
  // commit in one SQLite transaction, i.e. one sync of the WAL, and settles
  // their tickets; the others wait for theirs.
  std::mutex sync_mu_;  // guards the fields below
  std::condition_variable sync_cv_;
  bool syncing_ = false;
  std::uint64_t settled_ = 0;  // every ticket <= this is durable or failed
  std::map<std::uint64_t, Status> failed_;
  TermId persisted_terms_ = 0;  // dictionary ids <= this are on disk (leader only)
  std::atomic<std::uint64_t> commits_{0}, syncs_{0};
};

Status StoreImpl::Resolve(const WriteBatch& batch,
                          const std::vector<TermId>& local,
                          WriteBatch::Ref ref,
                          const char* field,
                          std::size_t op,
                          TermId* out) const {
  if (ref & WriteBatch::kLocalBit) {
    std::size_t i = ref & ~WriteBatch::kLocalBit;
    if (i >= local.size()) {
      return InvalidArgumentError("write batch operation " + std::to_string(op + 1) + ": " + field +
                                  " refers to a term the batch does not hold");
    }
    *out = local[i];
  } else {
    if (ref == kAny || ref > dict_->size()) {
      return InvalidArgumentError("write batch operation " + std::to_string(op + 1) + ": " + field +
                                  " is term id " + std::to_string(ref) +
                                  ", which this store does not know; take ids from a Snapshot of "
                                  "the same store");
    }
    *out = ref;
  }
  (void)batch;
  return Status::Ok();
}

Result<std::uint64_t> StoreImpl::Stage(const WriteBatch& batch) {
  if (batch.empty()) return std::uint64_t{0};
  if (options_.read_only) {
    return FailedPreconditionError("the knowledge base " + path_.string() +
                                   " is open read-only; reopen it writable to change it");
  }
  for (const auto& [k, v] : batch.meta()) {
    if (k.rfind("somkb.", 0) == 0) {
      return InvalidArgumentError("metadata key '" + k +
                                  "' is reserved (prefix 'somkb.'); use another key");
    }
  }
  std::lock_guard<std::mutex> lock(commit_mu_);
  // On top of the commits still waiting for their sync: a batch computed
  // from GetLatestSnapshot() applies to the state it was computed from.
  std::shared_ptr<const SnapshotState> cur = Staged();

  // Validate the shape of every quad before the dictionary grows.
  const std::size_t n_terms = batch.local_term_count();
  auto kind_of = [&](WriteBatch::Ref r) {
    if (r & WriteBatch::kLocalBit) {
      std::size_t i = r & ~WriteBatch::kLocalBit;
      return i < n_terms ? batch.local_term(i).kind : TermKind::kIri;
    }
    return (r != kAny && r <= dict_->size()) ? dict_->Get(r).kind : TermKind::kIri;
  };
  const auto& ops = batch.ops();
  for (std::size_t i = 0; i < ops.size(); ++i) {
    if (kind_of(ops[i].s) == TermKind::kLiteral) {
      return InvalidArgumentError("write batch operation " + std::to_string(i + 1) +
                                  ": a literal cannot be a subject");
    }
    if (kind_of(ops[i].p) != TermKind::kIri) {
      return InvalidArgumentError("write batch operation " + std::to_string(i + 1) +
                                  ": the predicate must be an IRI");
    }
    if (kind_of(ops[i].g) != TermKind::kIri) {
      return InvalidArgumentError("write batch operation " + std::to_string(i + 1) +
                                  ": the graph must be an IRI");
    }
  }
  std::size_t text_bytes = 0;
  for (std::size_t i = 0; i < n_terms; ++i) {
    TermView t = batch.local_term(i);
    if (t.value.size() > Dictionary::kMaxValueBytes) {
      return InvalidArgumentError("a term of " + std::to_string(t.value.size()) +
                                  " bytes is larger than the 16 MiB a term may hold; store large "
                                  "text as a rule source or refer to a file");
    }
    text_bytes += t.value.size() + t.language.size() + 9;  // 9: the longest record header
  }
  if (!dict_->HasRoom(text_bytes)) {
    return ResourceExhaustedError(
        "the term dictionary is full (4 GiB of term text); split the knowledge base");
  }
  if (dict_->size() + n_terms > Dictionary::kMaxTerms) {
    return ResourceExhaustedError(
        "the dictionary would exceed 2^30 terms; split the knowledge base");
  }

  // Map the batch's own terms onto dictionary ids (new terms are appended;
  // readers ignore ids above their snapshot's term_count).
  dict_->Reserve(n_terms);
  std::vector<TermId> local(n_terms);
  for (std::size_t i = 0; i < n_terms; ++i) {
    local[i] = dict_->Intern(batch.local_term(i), batch.local_term_hash(i));
  }

  std::vector<Quad> quads(ops.size());
  bool adds_only = true;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    SOMKB_RETURN_IF_ERROR(Resolve(batch, local, ops[i].s, "subject", i, &quads[i].s));
    SOMKB_RETURN_IF_ERROR(Resolve(batch, local, ops[i].p, "predicate", i, &quads[i].p));
    SOMKB_RETURN_IF_ERROR(Resolve(batch, local, ops[i].o, "object", i, &quads[i].o));
    SOMKB_RETURN_IF_ERROR(Resolve(batch, local, ops[i].g, "graph", i, &quads[i].g));
    adds_only = adds_only && ops[i].add;
  }

  Snapshot view(cur);
  std::vector<Quad> adds, dels;
  if (adds_only) {
    std::sort(quads.begin(), quads.end(), ByGraphSpo);
    quads.erase(std::unique(quads.begin(), quads.end()), quads.end());
    adds.reserve(quads.size());
    for (const Quad& q : quads)
      if (!view.Contains(q)) adds.push_back(q);
  } else {
    std::unordered_map<Quad, bool, QuadHash> state;  // quad -> present after the ops so far
    for (std::size_t i = 0; i < ops.size(); ++i) state[quads[i]] = ops[i].add;
    for (const auto& [q, present] : state) {
      bool before = view.Contains(q);
      if (present && !before) adds.push_back(q);
      if (!present && before) dels.push_back(q);
    }
    std::sort(adds.begin(), adds.end(), ByGraphSpo);
    std::sort(dels.begin(), dels.end(), ByGraphSpo);
  }

  // Rules and metadata: copy-on-write maps.
  auto rules = cur->rules;
  if (!batch.rule_ops().empty()) {
    auto m = std::make_shared<std::map<std::string, std::string>>(*cur->rules);
    for (const auto& r : batch.rule_ops()) {
      if (r.put)
        (*m)[r.name] = r.text;
      else
        m->erase(r.name);
    }
    rules = std::move(m);
  }
  auto meta = cur->meta;
  if (!batch.meta().empty()) {
    auto m = std::make_shared<std::map<std::string, std::string>>(*cur->meta);
    for (const auto& [k, v] : batch.meta()) (*m)[k] = v;
    meta = std::move(m);
  }

  const TermId term_count = dict_->size();
  // Publish: rebuild the touched graphs' indexes, then swap the pointer.
  auto next = std::make_shared<SnapshotState>();
  next->dict = dict_;
  next->rules = std::move(rules);
  next->meta = std::move(meta);
  next->version = cur->version + 1;
  next->term_count = term_count;
  std::map<TermId, std::shared_ptr<const GraphIndex>> graphs;
  for (const auto& gi : cur->graphs) graphs[gi->graph] = gi;
  std::size_t ai = 0, di = 0;
  while (ai < adds.size() || di < dels.size()) {
    TermId g = ai < adds.size() ? adds[ai].g : dels[di].g;
    if (di < dels.size()) g = std::min(g, dels[di].g);
    std::vector<Key> ga, gd;
    for (; ai < adds.size() && adds[ai].g == g; ++ai)
      ga.push_back(Key{adds[ai].s, adds[ai].p, adds[ai].o});
    for (; di < dels.size() && dels[di].g == g; ++di)
      gd.push_back(Key{dels[di].s, dels[di].p, dels[di].o});
    auto it = graphs.find(g);
    std::shared_ptr<const GraphIndex> old = it == graphs.end() ? nullptr : it->second;
    auto updated = ApplyToGraph(old, g, std::move(ga), std::move(gd), options_.max_deltas);
    if (updated)
      graphs[g] = std::move(updated);
    else
      graphs.erase(g);
  }
  for (auto& [g, gi] : graphs) {
    next->size += gi->count;
    next->graphs.push_back(std::move(gi));
  }
  const bool keep_delta = adds.size() + dels.size() <= options_.max_delta_quads;
  auto changes = std::make_shared<CommitDelta>();
  changes->base_version = cur->version;
  changes->version = next->version;
  changes->added = std::move(adds);
  changes->removed = std::move(dels);
  if (keep_delta) next->delta = changes;
  commits_.fetch_add(1, std::memory_order_relaxed);
  const std::uint64_t ticket = ++next_ticket_;
  if (!backend_) {
    std::lock_guard<std::mutex> swap(snap_mu_);
    ChainDeltas(current_, next.get());
    current_ = next;
    staged_ = std::move(next);
    return ticket;
  }
  Pending p;
  p.ticket = ticket;
  p.state = next;
  p.changes = std::move(changes);
  p.rules = batch.rule_ops();
  p.meta = batch.meta();
  p.first_new_term = staged_terms_ + 1;
  p.last_term = term_count;
  staged_terms_ = term_count;
  unsynced_.push_back(std::move(p));
  {
    std::lock_guard<std::mutex> swap(snap_mu_);
    staged_ = std::move(next);
  }
  return ticket;
}

// The last state of a synced group becomes what readers see, with the net
// changes of the whole group as its delta (readers' derived state steps from
// the version before the group to the one after it).
void StoreImpl::Publish(const std::vector<Pending>& group) {
  std::shared_ptr<const SnapshotState> last = group.back().state;
  if (group.size() > 1) {
    auto merged = std::make_shared<SnapshotState>(*last);
    merged->delta = nullptr;
    bool known = true;
    for (const Pending& p : group) known = known && p.state->delta != nullptr;
    if (known) {
      // +1 added, -1 removed; each commit's changes are real, so the sums
      // of a quad over the group are -1, 0 or +1.
      std::unordered_map<Quad, int, QuadHash> net;
      for (const Pending& p : group) {
        for (const Quad& q : p.changes->added) ++net[q];
        for (const Quad& q : p.changes->removed) --net[q];
      }
      auto delta = std::make_shared<CommitDelta>();
      delta->base_version = group.front().changes->base_version;
      delta->version = last->version;
      for (const auto& [q, n] : net) {
        if (n > 0) delta->added.push_back(q);
        if (n < 0) delta->removed.push_back(q);
      }
      std::sort(delta->added.begin(), delta->added.end(), ByGraphSpo);
      std::sort(delta->removed.begin(), delta->removed.end(), ByGraphSpo);
      merged->delta = std::move(delta);
    }
    last = std::move(merged);
  }
  std::lock_guard<std::mutex> swap(snap_mu_);
  if (last->delta) {
    // Readers see this state with the deltas published before it; a copy, as
    // the staged state may be the base of later stages.
    auto chained = std::make_shared<SnapshotState>(*last);
    ChainDeltas(current_, chained.get());
    last = std::move(chained);
  }
  current_ = std::move(last);
}

Status StoreImpl::AwaitDurable(std::uint64_t ticket) {
  if (!backend_ || ticket == 0) return Status::Ok();
  std::unique_lock<std::mutex> lock(sync_mu_);
  for (;;) {
    if (settled_ >= ticket) {
      auto it = failed_.find(ticket);
      if (it == failed_.end()) return Status::Ok();
      Status st = std::move(it->second);
      failed_.erase(it);
      return st;
    }
    if (!syncing_) break;
    sync_cv_.wait(lock);
  }
  // Leader: every commit staged so far (this one among them) in one
  // transaction, while new ones stage behind it for the next sync.
  syncing_ = true;
  lock.unlock();
  std::vector<Pending> group;
  {
    std::lock_guard<std::mutex> c(commit_mu_);
    group.swap(unsynced_);
  }
  std::vector<CommitData> data(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) {
    const Pending& p = group[i];
    CommitData& d = data[i];
    d.dict = dict_.get();
    d.first_new_term = p.first_new_term;
    d.last_term = p.last_term;
    d.adds = &p.changes->added;
    d.dels = &p.changes->removed;
    d.rules = &p.rules;
    d.meta = &p.meta;
    d.expected_version = p.changes->base_version;
    d.new_version = p.state->version;
  }
  Status st;
  try {
    st = backend_->Commit(data);
  } catch (const std::bad_alloc&) {
    st = ResourceExhaustedError("out of memory while committing; commit smaller batches");
  }
  std::vector<std::uint64_t> failed;
  std::uint64_t last = group.empty() ? ticket : group.back().ticket;
  if (st.ok()) {
    syncs_.fetch_add(1, std::memory_order_relaxed);
    if (!group.empty()) {
      persisted_terms_ = group.back().last_term;
      Publish(group);
    }
  } else {
    for (const Pending& p : group) failed.push_back(p.ticket);
    // What was staged on top of the failed commits fails with them; the
    // store goes back to its durable state.
    std::lock_guard<std::mutex> c(commit_mu_);
    for (const Pending& p : unsynced_) failed.push_back(p.ticket);
    if (!unsynced_.empty()) last = unsynced_.back().ticket;
    unsynced_.clear();
    staged_terms_ = persisted_terms_;
    std::lock_guard<std::mutex> swap(snap_mu_);
    staged_ = current_;
  }
  lock.lock();
  for (std::uint64_t t : failed) failed_[t] = st;
  settled_ = std::max(settled_, last);
  syncing_ = false;
  sync_cv_.notify_all();
  auto it = failed_.find(ticket);
  if (it == failed_.end()) return Status::Ok();
  Status mine = std::move(it->second);
  failed_.erase(it);
  return mine;
}

StoreStats StoreImpl::Stats() const {
  auto st = Current();
  StoreStats s;
  s.quads = st->size;
  s.terms = st->term_count;
  s.rule_sources = st->rules->size();
  for (const auto& gi : st->graphs) {
    s.per_graph[std::string(dict_->Get(gi->graph).value)] = gi->count;
    for (const auto& seg : gi->segments) s.memory_bytes += seg->memory_bytes();
  }
  s.memory_bytes += dict_->memory_bytes();
  if (backend_) s.file_bytes = backend_->FileBytes();
  if (backend_) s.checkpoints = backend_->checkpoints();
  s.commits = commits_.load(std::memory_order_relaxed);
  s.syncs = syncs_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace internal

TripleStore::TripleStore(std::unique_ptr<internal::StoreImpl> impl) : impl_(std::move(impl)) {}
TripleStore::~TripleStore() = default;

std::unique_ptr<TripleStore> TripleStore::OpenMemory(const StoreOptions& options) {
  StoreOptions o = options;
  o.read_only = false;
  return std::unique_ptr<TripleStore>(
      new TripleStore(std::make_unique<internal::StoreImpl>(o, std::filesystem::path())));
}

Result<std::unique_ptr<TripleStore>> TripleStore::Open(const std::filesystem::path& path,
                                                       const StoreOptions& options) {
  if (path.empty()) return InvalidArgumentError("no knowledge-base file given; pass --kb FILE.db");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return InvalidArgumentError(path.string() + " is a directory; give a file name such as kb.db");
  }
  try {
    SOMKB_ASSIGN_OR_RETURN(auto backend, internal::SqliteBackend::Open(path, options.read_only));
    auto impl = std::make_unique<internal::StoreImpl>(options, path);
    SOMKB_RETURN_IF_ERROR(impl->LoadFrom(std::move(backend)));
    // Loading builds large temporaries; hand their pages back to the system.
    malloc_trim(0);
    return std::unique_ptr<TripleStore>(new TripleStore(std::move(impl)));
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError("out of memory while opening " + path.string());
  }
}

Snapshot TripleStore::GetSnapshot() const { return Snapshot(impl_->Current()); }
Snapshot TripleStore::GetLatestSnapshot() const { return Snapshot(impl_->Staged()); }

Status TripleStore::Commit(const WriteBatch& batch) {
  SOMKB_ASSIGN_OR_RETURN(std::uint64_t ticket, Stage(batch));
  return AwaitDurable(ticket);
}

Result<std::uint64_t> TripleStore::Stage(const WriteBatch& batch) {
  try {
    return impl_->Stage(batch);
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError("out of memory while committing; commit smaller batches");
  }
}

Status TripleStore::AwaitDurable(std::uint64_t ticket) { return impl_->AwaitDurable(ticket); }

std::optional<TermId> TripleStore::Lookup(const TermView& term) const {
  return impl_->dict_->Lookup(term);
}
TermView TripleStore::Get(TermId id) const { return impl_->dict_->Get(id); }
StoreStats TripleStore::Stats() const { return impl_->Stats(); }
const std::filesystem::path& TripleStore::path() const { return impl_->path_; }

}  // namespace somkb::store
