// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/triple_store.h"

#include <malloc.h>

#include <algorithm>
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

class StoreImpl {
 public:
  StoreImpl(const StoreOptions& options, std::filesystem::path path)
      : options_(options), path_(std::move(path)), dict_(std::make_shared<Dictionary>()) {
    auto st = std::make_shared<SnapshotState>();
    st->dict = dict_;
    st->rules = std::make_shared<const std::map<std::string, std::string>>();
    st->meta = std::make_shared<const std::map<std::string, std::string>>();
    current_ = std::move(st);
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
    backend_ = std::move(backend);
    current_ = std::move(st);
    return Status::Ok();
  }

  std::shared_ptr<const SnapshotState> Current() const {
    std::lock_guard<std::mutex> lock(snap_mu_);
    return current_;
  }

  Status Commit(const WriteBatch& batch);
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

  mutable std::mutex snap_mu_;  // guards current_ (held only for a pointer copy/swap)
  std::shared_ptr<const SnapshotState> current_;
  std::mutex commit_mu_;        // one commit at a time
  TermId persisted_terms_ = 0;  // dictionary ids <= this are on disk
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

Status StoreImpl::Commit(const WriteBatch& batch) {
  if (batch.empty()) return Status::Ok();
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
  std::shared_ptr<const SnapshotState> cur = Current();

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
  if (backend_) {
    CommitData data;
    data.dict = dict_.get();
    data.first_new_term = persisted_terms_ + 1;
    data.last_term = term_count;
    data.adds = &adds;
    data.dels = &dels;
    data.rules = &batch.rule_ops();
    data.meta = &batch.meta();
    data.expected_version = cur->version;
    data.new_version = cur->version + 1;
    SOMKB_RETURN_IF_ERROR(backend_->Commit(data));
    persisted_terms_ = term_count;
  }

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
  if (adds.size() + dels.size() <= options_.max_delta_quads) {
    auto delta = std::make_shared<CommitDelta>();
    delta->added = std::move(adds);
    delta->removed = std::move(dels);
    next->delta = std::move(delta);
  }
  {
    std::lock_guard<std::mutex> swap(snap_mu_);
    current_ = std::move(next);
  }
  return Status::Ok();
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

Status TripleStore::Commit(const WriteBatch& batch) {
  try {
    return impl_->Commit(batch);
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError("out of memory while committing; commit smaller batches");
  }
}

std::optional<TermId> TripleStore::Lookup(const TermView& term) const {
  return impl_->dict_->Lookup(term);
}
TermView TripleStore::Get(TermId id) const { return impl_->dict_->Get(id); }
StoreStats TripleStore::Stats() const { return impl_->Stats(); }
const std::filesystem::path& TripleStore::path() const { return impl_->path_; }

}  // namespace somkb::store
