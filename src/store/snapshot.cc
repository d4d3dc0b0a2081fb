// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/snapshot.h"

#include <algorithm>

#include "store/index.h"

namespace somkb::store {

namespace internal {

struct CursorState {
  std::shared_ptr<const SnapshotState> state;
  Plan plan{};
  TermId graph = kAny;          // bound graph, or kAny for all
  std::size_t graph_index = 0;  // next graph to open
  const GraphIndex* gi = nullptr;
  std::size_t segment = 0;
  std::size_t last_del = 0;
  const Key* cur = nullptr;
  const Key* end = nullptr;

  void OpenSegment() {
    auto [first, last] = Range(gi->segments[segment]->add[plan.order], plan);
    cur = first;
    end = last;
  }
  bool OpenNextGraph() {
    const auto& graphs = state->graphs;
    while (graph_index < graphs.size()) {
      const GraphIndex* g = graphs[graph_index++].get();
      if (graph != kAny && g->graph != graph) continue;
      gi = g;
      segment = 0;
      last_del = 0;
      for (std::size_t j = 1; j < gi->segments.size(); ++j)
        if (!gi->segments[j]->del[kSpo].empty()) last_del = j;
      OpenSegment();
      return true;
    }
    gi = nullptr;
    return false;
  }
};

}  // namespace internal

using internal::CursorState;
using internal::GraphIndex;
using internal::Key;

QuadCursor::QuadCursor() = default;
QuadCursor::~QuadCursor() = default;
QuadCursor::QuadCursor(QuadCursor&&) noexcept = default;
QuadCursor& QuadCursor::operator=(QuadCursor&&) noexcept = default;

bool QuadCursor::Next(Quad* out) {
  CursorState* c = state_.get();
  if (c == nullptr || c->gi == nullptr) return false;
  for (;;) {
    while (c->cur != c->end) {
      Key spo = internal::ToSpo(c->plan.order, *c->cur++);
      if (c->segment < c->last_del && internal::RemovedAfter(*c->gi, c->segment, spo)) continue;
      *out = Quad{spo.a, spo.b, spo.c, c->gi->graph};
      return true;
    }
    if (c->segment + 1 < c->gi->segments.size()) {
      ++c->segment;
      c->OpenSegment();
    } else if (!c->OpenNextGraph()) {
      return false;
    }
  }
}

namespace {

// Visits the graphs a pattern selects; fn returns false to stop.
template <typename Fn>
void ForGraphs(const internal::SnapshotState* st, TermId g, Fn&& fn) {
  if (st == nullptr) return;
  if (g == kAny) {
    for (const auto& gi : st->graphs)
      if (!fn(*gi)) return;
    return;
  }
  auto it = std::lower_bound(st->graphs.begin(), st->graphs.end(), g,
                             [](const auto& gi, TermId id) { return gi->graph < id; });
  if (it != st->graphs.end() && (*it)->graph == g) fn(**it);
}

}  // namespace

void Snapshot::Scan(const QuadPattern& pattern, const std::function<bool(const Quad&)>& fn) const {
  internal::Plan plan = internal::PlanFor(pattern);
  ForGraphs(state_.get(), pattern.g, [&](const GraphIndex& gi) {
    return internal::ScanGraph(gi, plan, [&](TermId s, TermId p, TermId o) {
      return fn(Quad{s, p, o, gi.graph});
    });
  });
}

QuadCursor Snapshot::Match(const QuadPattern& pattern) const {
  QuadCursor cursor;
  if (!state_) return cursor;
  cursor.state_ = std::make_unique<CursorState>();
  CursorState* c = cursor.state_.get();
  c->state = state_;
  c->plan = internal::PlanFor(pattern);
  c->graph = pattern.g;
  if (pattern.g != kAny) {
    auto it = std::lower_bound(state_->graphs.begin(), state_->graphs.end(), pattern.g,
                               [](const auto& gi, TermId id) { return gi->graph < id; });
    c->graph_index = static_cast<std::size_t>(it - state_->graphs.begin());
  }
  c->OpenNextGraph();
  return cursor;
}

std::uint64_t Snapshot::Count(const QuadPattern& pattern) const {
  internal::Plan plan = internal::PlanFor(pattern);
  std::uint64_t n = 0;
  ForGraphs(state_.get(), pattern.g, [&](const GraphIndex& gi) {
    n += internal::GraphCount(gi, plan);
    return true;
  });
  return n;
}

bool Snapshot::Contains(const Quad& q) const {
  if (q.s == kAny || q.p == kAny || q.o == kAny || q.g == kAny)
    return Count(QuadPattern{q.s, q.p, q.o, q.g}) > 0;
  bool found = false;
  ForGraphs(state_.get(), q.g, [&](const GraphIndex& gi) {
    found = internal::GraphContains(gi, Key{q.s, q.p, q.o});
    return false;
  });
  return found;
}

std::uint64_t Snapshot::size() const { return state_ ? state_->size : 0; }

std::optional<TermId> Snapshot::Lookup(const TermView& term) const {
  if (!state_) return std::nullopt;
  auto id = state_->dict->Lookup(term);
  // Terms interned by a commit still in progress are not part of this view.
  if (id && *id > state_->term_count) return std::nullopt;
  return id;
}

TermView Snapshot::Get(TermId id) const { return state_->dict->Get(id); }

std::uint64_t Snapshot::term_count() const { return state_ ? state_->term_count : 0; }

std::vector<TermId> Snapshot::Graphs() const {
  std::vector<TermId> out;
  if (!state_) return out;
  for (const auto& gi : state_->graphs) out.push_back(gi->graph);
  return out;
}

std::vector<std::string> Snapshot::RuleSourceNames() const {
  std::vector<std::string> out;
  if (!state_ || !state_->rules) return out;
  for (const auto& [name, text] : *state_->rules) out.push_back(name);
  return out;
}

std::optional<std::string> Snapshot::RuleSource(const std::string& name) const {
  if (!state_ || !state_->rules) return std::nullopt;
  auto it = state_->rules->find(name);
  if (it == state_->rules->end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> Snapshot::Meta(const std::string& key) const {
  if (!state_ || !state_->meta) return std::nullopt;
  auto it = state_->meta->find(key);
  if (it == state_->meta->end()) return std::nullopt;
  return it->second;
}

std::map<std::string, std::string> Snapshot::MetaWithPrefix(const std::string& prefix) const {
  std::map<std::string, std::string> out;
  if (!state_ || !state_->meta) return out;
  for (auto it = state_->meta->lower_bound(prefix);
       it != state_->meta->end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
    out.insert(*it);
  }
  return out;
}

std::uint64_t Snapshot::version() const { return state_ ? state_->version : 0; }
const CommitDelta* Snapshot::delta() const { return state_ ? state_->delta.get() : nullptr; }

bool Snapshot::DeltasSince(std::uint64_t version, std::vector<const CommitDelta*>* out) const {
  out->clear();
  if (!state_ || !state_->delta) return false;
  if (state_->version == version) return true;
  const CommitDelta* d = state_->delta.get();
  out->push_back(d);
  for (const auto& e : state_->earlier) {
    if (d->base_version == version) break;
    // Each step must end where the next one starts.
    if (e->version != d->base_version) return false;
    d = e.get();
    out->push_back(d);
  }
  if (d->base_version != version) {
    out->clear();
    return false;
  }
  std::reverse(out->begin(), out->end());
  return true;
}

}  // namespace somkb::store
