// SPDX-License-Identifier: BSD-3-Clause
#include "engine/machine.h"

#include <cstring>
#include <iostream>
#include <new>
#include <set>
#include <unordered_set>
#include <utility>

#include "engine/arith.h"
#include "engine/atom_table.h"
#include "engine/term_copy.h"
#include "engine/writer.h"
#include "somkb/base/check.h"

namespace somkb::engine::internal {
namespace {

constexpr uint64_t kFrameBody = 0;
constexpr uint64_t kFrameGoal = 1;
constexpr uint32_t kFrameSize = 6;
// Unify and Compare poll the query's limits every kPollMask + 1 compound pairs.
constexpr uint64_t kPollMask = (uint64_t{1} << 16) - 1;

// A canonical byte string of a term up to variable renaming (for tables).
void VariantKey(const Store& s, Cell t, std::string& out) {
  std::unordered_map<uint64_t, uint32_t> vars;  // empty (no allocation) for ground terms
  // Reused: $tbl_add computes a key for every answer found.
  thread_local std::vector<Cell> stack;
  stack.clear();
  stack.push_back(t);
  while (!stack.empty()) {
    Cell c = Deref(s, stack.back());
    stack.pop_back();
    out.push_back(static_cast<char>(c.tag));
    uint64_t v = c.value;
    uint32_t aux = 0;
    switch (c.tag) {
      case kRef: {
        auto [it, inserted] = vars.emplace(c.value, static_cast<uint32_t>(vars.size()));
        v = it->second;
        break;
      }
      case kStr: {
        const Cell& f = s[c.value];
        v = f.value;
        aux = f.aux;
        for (uint32_t i = f.aux; i-- > 0;) stack.push_back(s[c.value + 1 + i]);
        break;
      }
      case kString: {
        std::string text = StringText(s, c);
        v = text.size();
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
        out.append(text);
        continue;
      }
      default:
        break;
    }
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
    out.append(reinterpret_cast<const char*>(&aux), sizeof aux);
  }
}

// Buffers kept between queries on one thread. A query's heap grows from
// empty by doubling; with a fresh allocation each time, large queries pay
// for the copies and, above malloc's mmap threshold, for a page fault on
// every new page. Reusing the last query's (cleared) buffers avoids both.
// Only buffers up to kMaxCachedBytes are kept, so an idle thread holds at
// most that much per buffer.
struct BufferCache {
  Store heap;
  std::vector<TrailEntry> trail;
};
thread_local BufferCache tls_buffers;
constexpr size_t kMaxCachedBytes = size_t{256} << 20;

template <typename V>
void TakeCached(V& from, V& to) {
  to = std::move(from);
  from = V();
  to.clear();
}

template <typename V>
void GiveCached(V& from, V& to) {
  if (from.capacity() * sizeof(typename V::value_type) > kMaxCachedBytes) return;
  if (from.capacity() <= to.capacity()) return;
  from.clear();
  to = std::move(from);
}

}  // namespace

Machine::Machine(Program* program, Engine* engine, QueryOptions options)
    : program_(program), engine_(engine), options_(std::move(options)) {
  query_gen_ = program_->RegisterQuery();
  args_.resize(256);
  TakeCached(tls_buffers.heap, heap_);
  TakeCached(tls_buffers.trail, trail_);
  heap_.reserve(1 << 12);
  start_ = std::chrono::steady_clock::now();
  max_inferences_ = options_.limits.max_inferences;
  if (options_.limits.timeout.count() > 0) {
    has_deadline_ = true;
    deadline_ = start_ + options_.limits.timeout;
  }
  heap_.push_back(MakeAtomCell(Atoms().nil));  // index 0 is never a variable
  pred_tbl_add_ = program_->Lookup(Intern("$tbl_add"), 2);
  pred_tbl_run_ = program_->Lookup(Intern("$tbl_run"), 1);
}

Machine::~Machine() {
  Flush();
  redirect_ = nullptr;
  stream_table_.reset();  // flushes and closes the query's streams
  cps_.clear();
  program_->UnregisterQuery(query_gen_);
  GiveCached(heap_, tls_buffers.heap);
  GiveCached(trail_, tls_buffers.trail);
  // Last: nothing of this query refers to its atoms any more.
  ReleaseAtoms(&atom_scope_);
}

void Machine::SetGoal(Cell goal) {
  pend_clause_ = nullptr;
  cont_ = PushFrame(kFrameGoal, goal, 0, kNone, kNone, 0);
  // A barrier at the bottom so that the goal's cut is local to it.
  started_ = false;
  done_ = false;
}

void Machine::Close() {
  cps_.clear();
  collectors_.clear();
  done_ = true;
}

// The list of cells cell(0) .. cell(n - 1), ending in `tail`.
template <typename CellAt>
Cell Machine::NewListOf(size_t n, CellAt cell, Cell tail) {
  if (n == 0) return tail;
  // One growth and a forward fill: findall/sort results are long lists.
  const uint64_t base = heap_.size();
  // Grown, not resized: resize() writes every new cell once before the fill
  // below, with no poll, and on memory not touched yet (a fresh thread's
  // heap, the first long result of a query) that first write is where the
  // pages are faulted in: 48 MB for a million elements, 150-250 ms with no
  // poll on a loaded machine. The fill writes each cell once, polling.
  heap_.Grow(3 * n);
  const Cell dot = MakeFunctorCell(Atoms().dot, 2);
  Cell* out = heap_.data() + base;
  for (size_t k = 0; k < n; ++k) {
    // A builtin's million-element result is seconds of work on a loaded
    // machine. A poll that throws drops the cells not written yet (they
    // are above every choice point's heap top, so the unwinding would too).
    if ((k & (kWorkPerPoll - 1)) == kWorkPerPoll - 1) {
      try {
        PollWork(kWorkPerPoll);
      } catch (...) {
        heap_.resize(base);
        throw;
      }
      out = heap_.data() + base;
    }
    out[3 * k] = dot;
    out[3 * k + 1] = cell(k);
    out[3 * k + 2] = k + 1 < n ? MakeStrCell(base + 3 * (k + 1)) : tail;
  }
  return MakeStrCell(base);
}

Cell Machine::NewList(const std::vector<Cell>& items, Cell tail) {
  return NewListOf(
      items.size(), [&](size_t k) { return items[k]; }, tail);
}

Cell Machine::NewList(std::span<const TermRef> items, Cell tail) {
  // Straight from the builtin's terms: a copy of a million cells first is
  // 16 MB more to fault in with no poll.
  return NewListOf(
      items.size(), [&](size_t k) { return items[k].cell(); }, tail);
}

uint64_t Machine::PushFrame(
    uint64_t kind, Cell a, uint64_t pc, uint64_t env, uint64_t next, uint64_t cut_b) {
  uint64_t f = heap_.size();
  heap_.push_back(Cell{kind, kFrameSize, kFrame});
  heap_.push_back(a);
  heap_.push_back(MakeRawCell(pc));
  heap_.push_back(env == kNone ? MakeRawCell(kNone) : MakeRef(env));
  heap_.push_back(next == kNone ? MakeRawCell(kNone) : MakeRef(next));
  heap_.push_back(MakeRawCell(cut_b));
  return f;
}

uint64_t Machine::SaveArgs(uint32_t n) {
  uint64_t b = heap_.size();
  heap_.push_back(Cell{0, n + 1, kFrame});
  for (uint32_t i = 0; i < n; ++i) heap_.push_back(args_[i]);
  return b;
}

void Machine::RestoreArgs(uint64_t block, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) args_[i] = heap_[block + 1 + i];
}

ChoicePoint& Machine::PushCp(CpKind kind) {
  ChoicePoint& cp = cps_.emplace_back();
  cp.kind = kind;
  cp.heap_top = heap_.size();
  cp.trail_top = trail_.size();
  cp.cont = cont_;
  return cp;
}

void Machine::PopCp() {
  ChoicePoint& cp = cps_.back();
  if (cp.kind == CpKind::kFindall) {
    if (!collectors_.empty()) collectors_.pop_back();
  } else if (cp.kind == CpKind::kTableIter) {
    // Abandoned evaluation (cut or exception): forget the partial table.
    size_t id = cp.aux;
    if (!table_stack_.empty() && table_stack_.back() == id) table_stack_.pop_back();
    // By key: a scan of the index per abandoned table made unwinding 20,000
    // nested evaluations (a time limit inside a right-recursive chain) take
    // seconds after the error was raised.
    if (id < tables_.size()) {
      auto it = table_index_.find(tables_[id]->key);
      if (it != table_index_.end() && it->second == id) table_index_.erase(it);
    }
  }
  cps_.pop_back();
}

void Machine::CutTo(uint64_t height) {
  while (cps_.size() > height) PopCp();
}

void Machine::UndoTrail(uint64_t mark) {
  while (trail_.size() > mark) {
    const TrailEntry& e = trail_.back();
    heap_[e.index] = e.old;
    trail_.pop_back();
  }
}

bool Machine::Occurs(uint64_t var, Cell t) const {
  std::vector<Cell> stack{t};
  // Past as many compounds as the heap has cells, t is cyclic (or shares
  // much): each compound is then entered once.
  std::unordered_set<uint64_t> entered;
  uint64_t compounds = 0;
  const uint64_t remember_after = heap_.size() + 64;
  while (!stack.empty()) {
    Cell c = internal::Deref(heap_, stack.back());
    stack.pop_back();
    if (c.tag == kRef) {
      if (c.value == var) return true;
    } else if (c.tag == kStr) {
      if (++compounds > remember_after && !entered.insert(c.value).second) continue;
      uint32_t n = heap_[c.value].aux;
      for (uint32_t i = 0; i < n; ++i) stack.push_back(heap_[c.value + 1 + i]);
    }
  }
  return false;
}

bool Machine::Unify(Cell a, Cell b) {
  bool occurs = occurs_check_call_ || program_->occurs_check.load(std::memory_order_relaxed);
  // A shared scratch stack: [base, end) belongs to this call.
  std::vector<std::pair<Cell, Cell>>& stack = unify_stack_;
  size_t base = stack.size();
  // Rational trees: two trees meet fewer compound pairs than the heap has
  // cells. Past that, pairs already entered are taken as unified (they are,
  // or the unification fails elsewhere), which ends it on cyclic terms.
  uint64_t pairs = 0;
  const uint64_t remember_after = heap_.size() + 64;
  while (true) {
    a = Deref(a);
    b = Deref(b);
    if (a.tag == kRef) {
      if (b.tag == kRef) {
        if (a.value != b.value) {
          if (a.value < b.value) {
            Bind(b.value, a);
          } else {
            Bind(a.value, b);
          }
        }
      } else {
        if (occurs && b.tag == kStr && Occurs(a.value, b)) {
          stack.resize(base);
          return false;
        }
        Bind(a.value, b);
      }
    } else if (b.tag == kRef) {
      if (occurs && a.tag == kStr && Occurs(b.value, a)) {
        stack.resize(base);
        return false;
      }
      Bind(b.value, a);
    } else if (a.tag != b.tag) {
      stack.resize(base);
      return false;
    } else if (a.tag == kStr) {
      if (a.value != b.value) {
        const Cell& fa = heap_[a.value];
        const Cell& fb = heap_[b.value];
        if (fa.value != fb.value || fa.aux != fb.aux) {
          stack.resize(base);
          return false;
        }
        if ((++pairs & kPollMask) == 0) PollLimits();
        if (pairs > remember_after && !EnterPair(a.value, b.value, pairs - remember_after)) {
          // Already entered: nothing more to do for this pair.
        } else {
          uint32_t n = fa.aux;
          for (uint32_t i = n; i-- > 1;)
            stack.emplace_back(heap_[a.value + 1 + i], heap_[b.value + 1 + i]);
          a = heap_[a.value + 1];
          b = heap_[b.value + 1];
          continue;
        }
      }
    } else if (a.tag == kString) {
      if (a.value != b.value) {
        const Cell& ha = heap_[a.value];
        const Cell& hb = heap_[b.value];
        bool same = ha.aux == hb.aux;
        size_t words = (ha.aux + 7) / 8;
        for (size_t i = 1; same && i <= words; ++i)
          same = heap_[a.value + i].value == heap_[b.value + i].value;
        if (!same) {
          stack.resize(base);
          return false;
        }
      }
    } else if (a.value != b.value) {
      stack.resize(base);
      return false;
    }
    if (stack.size() == base) {
      if (pairs > remember_after) entered_pairs_.clear();
      return true;
    }
    a = stack.back().first;
    b = stack.back().second;
    stack.pop_back();
  }
}

bool Machine::EnterPair(uint64_t a, uint64_t b, uint64_t n) {
  if (n == 1) entered_pairs_.clear();  // left over from a unification that failed or threw
  return entered_pairs_.insert({a, b}).second;
}

void Machine::PollDeadline() {
  const WellKnownAtoms& A = Atoms();
  if (options_.limits.cancel != nullptr &&
      options_.limits.cancel->load(std::memory_order_relaxed)) {
    ThrowResource(A.cancelled);
  }
  if (has_deadline_ && std::chrono::steady_clock::now() > deadline_) ThrowResource(A.time);
}

void Machine::PollLimits() {
  PollDeadline();
  if (UsedBytes() > options_.limits.max_memory_bytes) ThrowResource(Atoms().memory);
}

size_t Machine::UsedBytes() const {
  size_t bytes = heap_.size() * sizeof(Cell) + trail_.size() * sizeof(TrailEntry) +
                 cps_.size() * sizeof(ChoicePoint) + program_bytes_ + table_bytes_ +
                 static_cast<size_t>(ThreadAtomBytes() - atom_bytes_mark_);
  for (const Collector& c : collectors_) bytes += c.store.size() * sizeof(Cell);
  for (const std::string& s : captures_) bytes += s.size();
  return bytes;
}

void Machine::Charge(size_t bytes) {
  const size_t limit = options_.limits.max_memory_bytes;
  if (bytes > limit || UsedBytes() > limit - bytes) ThrowResource(Atoms().memory);
}

bool Machine::UnifyWithOccursCheck(Cell a, Cell b) {
  // Per call: the flag belongs to this query, never to the shared program.
  const bool old = occurs_check_call_;
  occurs_check_call_ = true;
  struct Restore {
    bool& flag;
    bool old;
    ~Restore() { flag = old; }
  } restore{occurs_check_call_, old};
  return Unify(a, b);
}

// Standard order: Var < Number < Atom < String < Compound.
int Machine::Compare(Cell a, Cell b) const {
  auto rank = [](const Cell& c) {
    switch (c.tag) {
      case kRef:
        return 0;
      case kInt:
      case kFloat:
        return 1;
      case kAtom:
        return 3;
      case kString:
        return 4;
      default:
        return 5;
    }
  };
  // Two integers or two atoms (most comparisons in sorts) need no stack.
  a = internal::Deref(heap_, a);
  b = internal::Deref(heap_, b);
  if (a.tag == kInt && b.tag == kInt) return IntOf(a) < IntOf(b) ? -1 : IntOf(a) > IntOf(b) ? 1 : 0;
  if (a.tag == kAtom && b.tag == kAtom) {
    if (a.value == b.value) return 0;
    const int c = Name(AtomOf(a)).compare(Name(AtomOf(b)));
    return c < 0 ? -1 : c > 0 ? 1 : 0;
  }
  // A member scratch stack: Compare runs millions of times in sorts and is
  // never re-entered, so it must not allocate per call.
  std::vector<std::pair<Cell, Cell>>& stack = compare_stack_;
  stack.clear();
  stack.emplace_back(a, b);
  // As in Unify: past as many compound pairs as the heap has cells, a pair
  // entered before compares equal here (coinduction on rational trees).
  uint64_t pairs = 0;
  const uint64_t remember_after = heap_.size() + 64;
  std::set<std::pair<uint64_t, uint64_t>> entered;
  while (!stack.empty()) {
    Cell x = internal::Deref(heap_, stack.back().first);
    Cell y = internal::Deref(heap_, stack.back().second);
    stack.pop_back();
    int rx = rank(x), ry = rank(y);
    if (rx != ry) return rx < ry ? -1 : 1;
    switch (x.tag) {
      case kRef:
        if (x.value != y.value) return x.value < y.value ? -1 : 1;
        break;
      case kInt:
      case kFloat: {
        if (x.tag == kInt && y.tag == kInt) {
          if (IntOf(x) != IntOf(y)) return IntOf(x) < IntOf(y) ? -1 : 1;
          break;
        }
        double dx = x.tag == kInt ? static_cast<double>(IntOf(x)) : FloatOf(x);
        double dy = y.tag == kInt ? static_cast<double>(IntOf(y)) : FloatOf(y);
        if (dx < dy) return -1;
        if (dx > dy) return 1;
        if (x.tag != y.tag) return x.tag == kFloat ? -1 : 1;  // 1.0 @< 1
        break;
      }
      case kAtom:
        if (x.value != y.value) {
          int c = Name(AtomOf(x)).compare(Name(AtomOf(y)));
          if (c != 0) return c < 0 ? -1 : 1;
        }
        break;
      case kString: {
        int c = StringText(heap_, x).compare(StringText(heap_, y));
        if (c != 0) return c < 0 ? -1 : 1;
        break;
      }
      case kStr: {
        if (x.value == y.value) break;
        const Cell& fx = heap_[x.value];
        const Cell& fy = heap_[y.value];
        if (fx.aux != fy.aux) return fx.aux < fy.aux ? -1 : 1;
        if (fx.value != fy.value) {
          int c = Name(AtomOf(fx)).compare(Name(AtomOf(fy)));
          if (c != 0) return c < 0 ? -1 : 1;
        }
        // Polling may raise (and moves the deadline's grace): not const.
        if ((++pairs & kPollMask) == 0) const_cast<Machine*>(this)->PollLimits();
        if (pairs > remember_after && !entered.insert({x.value, y.value}).second) break;
        for (uint32_t i = fx.aux; i-- > 0;)
          stack.emplace_back(heap_[x.value + 1 + i], heap_[y.value + 1 + i]);
        break;
      }
      default:
        break;
    }
  }
  return 0;
}

// --- clause templates -------------------------------------------------------

Cell Machine::Build(const Clause& c, Cell t, uint64_t env) {
  std::vector<BuildItem>& stack = build_stack_;
  size_t base0 = stack.size();
  auto one = [&](Cell x) -> Cell {
    switch (x.tag) {
      case kVarSlot:
        return SlotValue(env, x.value);
      case kStr: {
        const Cell f = c.cells[x.value];
        uint64_t base = heap_.size();
        heap_.resize(base + 1 + f.aux);
        heap_[base] = f;
        for (uint32_t i = f.aux; i-- > 0;)
          stack.push_back({c.cells[x.value + 1 + i], base + 1 + i});
        return MakeStrCell(base);
      }
      case kString: {
        uint64_t base = heap_.size();
        size_t n = StringBlockSize(c.cells[x.value].aux);
        for (size_t i = 0; i < n; ++i) heap_.push_back(c.cells[x.value + i]);
        return Cell{base, 0, kString};
      }
      default:
        return x;
    }
  };
  Cell root = one(t);
  while (stack.size() > base0) {
    BuildItem it = stack.back();
    stack.pop_back();
    Cell v = one(it.t);
    heap_[it.slot] = v;
  }
  return root;
}

bool Machine::UnifyHead(const Clause& c, Cell t, Cell v, uint64_t env) {
  // Fast paths first; nested structure goes through an explicit stack.
  std::vector<std::pair<Cell, Cell>>* stack = nullptr;
  std::vector<std::pair<Cell, Cell>>& local = head_stack_;
  local.clear();  // UnifyHead is never re-entered
  const size_t base = 0;
  while (true) {
    switch (t.tag) {
      case kVarSlot: {
        uint64_t idx = env + 1 + t.value;
        Cell s = heap_[idx];
        if (s.tag == kUnset) {
          Cell d = Deref(v);
          heap_[idx] = d;
        } else if (!Unify(MakeRef(idx), v)) {
          return false;
        }
        break;
      }
      case kStr: {
        Cell d = Deref(v);
        if (d.tag == kRef) {
          Cell built = Build(c, t, env);
          if (program_->occurs_check.load(std::memory_order_relaxed) && Occurs(d.value, built))
            return false;
          Bind(d.value, built);
        } else if (d.tag == kStr) {
          const Cell& f = heap_[d.value];
          const Cell& tf = c.cells[t.value];
          if (f.value != tf.value || f.aux != tf.aux) return false;
          if (stack == nullptr) stack = &local;
          uint32_t n = tf.aux;
          for (uint32_t i = n; i-- > 1;)
            stack->emplace_back(c.cells[t.value + 1 + i], heap_[d.value + 1 + i]);
          t = c.cells[t.value + 1];
          v = heap_[d.value + 1];
          continue;
        } else {
          return false;
        }
        break;
      }
      case kString: {
        Cell d = Deref(v);
        if (d.tag == kRef) {
          Bind(d.value, Build(c, t, env));
        } else if (d.tag != kString) {
          return false;
        } else {
          const Cell& h = c.cells[t.value];
          if (heap_[d.value].aux != h.aux) return false;
          size_t words = (h.aux + 7) / 8;
          for (size_t i = 1; i <= words; ++i) {
            if (heap_[d.value + i].value != c.cells[t.value + i].value) return false;
          }
        }
        break;
      }
      default: {
        Cell d = Deref(v);
        if (d.tag == kRef) {
          Bind(d.value, t);
        } else if (d.tag != t.tag || d.value != t.value) {
          return false;
        }
        break;
      }
    }
    if (stack == nullptr || stack->size() == base) return true;
    t = stack->back().first;
    v = stack->back().second;
    stack->pop_back();
  }
}

void Machine::LoadArgs(const Clause& c, Cell goal, uint64_t env, uint32_t n) {
  if (args_.size() < n) args_.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    Cell a = c.cells[goal.value + 1 + i];
    switch (a.tag) {
      case kVarSlot:
        args_[i] = SlotValue(env, a.value);
        break;
      case kStr:
      case kString:
        args_[i] = Build(c, a, env);
        break;
      default:
        args_[i] = a;
    }
  }
}

void Machine::RenameClause(const Clause& c, Cell* head, Cell* body) {
  uint64_t env = heap_.size();
  heap_.push_back(Cell{0, c.num_vars + 1, kFrame});
  heap_.resize(env + 1 + c.num_vars, Cell{0, 0, kUnset});
  *head = Build(c, c.head, env);
  *body = Build(c, c.body_term, env);
}

bool Machine::Matches(Cell head, const Clause& c) {
  ChoicePoint& cp = PushCp(CpKind::kBarrier);
  uint64_t mark = cp.trail_top;
  uint64_t htop = cp.heap_top;
  Cell h, b;
  RenameClause(c, &h, &b);
  bool u = Unify(head, h);
  UndoTrail(mark);
  heap_.resize(htop);
  cps_.pop_back();
  return u;
}

// --- solving ------------------------------------------------------------------

Clause* Machine::NextCandidate(ClauseIter& it) {
  while (true) {
    uint32_t pos;
    if (it.list != nullptr) {
      if (it.pos < it.list_size) {
        pos = it.list[it.pos++];
        if (pos >= it.size) continue;
      } else {
        it.list = nullptr;
        it.pos = it.tail_start;
        continue;
      }
    } else {
      if (it.pos >= it.size) return nullptr;
      pos = it.pos++;
    }
    Clause* c = it.arr->slots[pos];
    if (!c->visible(it.gen)) continue;
    bool ok = true;
    // nkeys is 0 when no argument of the call is bound (a full scan).
    for (uint8_t k = 0; k < it.nkeys; ++k) {
      const ArgKey& a = it.keys[k];
      const ArgKey& b = c->keys[k];
      if (a.tag != 0 && b.tag != 0 && !(a == b)) {
        ok = false;
        break;
      }
    }
    if (ok) return c;
  }
}

[[noreturn]] void Machine::ThrowUnknown(Predicate* p) {
  Cell pi = NewCompound(Atoms().slash, {MakeAtomCell(p->name), MakeIntCell(p->arity)});
  Cell formal = NewCompound(Atoms().existence_error, {MakeAtomCell(Atoms().procedure), pi});
  ThrowError(formal, NewVar());
}

bool Machine::Unknown(Predicate* p) {
  int mode = program_->unknown_error.load();
  if (mode == 1) ThrowUnknown(p);
  if (mode == 2) {
    Flush();
    std::string pi;
    AppendAtom(pi, Name(p->name), true);
    std::cerr << "Warning: Unknown procedure: " << pi << "/" << p->arity << "\n";
  }
  return false;
}

void Machine::CheckBody(Cell goal) {
  const WellKnownAtoms& A = Atoms();
  std::vector<Cell> stack{goal};
  while (!stack.empty()) {
    Cell g = Deref(stack.back());
    stack.pop_back();
    if (g.tag == kInt || g.tag == kFloat || g.tag == kString) {
      ThrowError(NewCompound(A.type_error, {MakeAtomCell(A.callable), Deref(goal)}), NewVar());
    }
    if (g.tag == kStr && heap_[g.value].aux == 2) {
      AtomId n = AtomOf(heap_[g.value]);
      if (n == A.comma || n == A.semicolon || n == A.arrow || n == A.soft_arrow) {
        stack.push_back(heap_[g.value + 1]);
        stack.push_back(heap_[g.value + 2]);
      }
    }
  }
}

bool Machine::ResolveFew(Predicate* p, ClauseArray* arr, uint32_t size, uint32_t n) {
  // A few clauses, no index: scan them on the first argument's key, and
  // compute the other arguments' keys only when the first leaves more than
  // one candidate (they may still tell the candidates apart).
  const uint64_t gen = program_->generation();
  const uint8_t nkeys = static_cast<uint8_t>(n < kMaxIndexedArgs ? n : kMaxIndexedArgs);
  Clause* const* slots = arr->slots.get();
  ArgKey keys[kMaxIndexedArgs];
  uint8_t used = nkeys == 0 ? 0 : 1;
  if (used != 0) keys[0] = KeyOf(heap_, args_[0]);
  auto fits = [&](const Clause* c) {
    if (!c->visible(gen)) return false;
    for (uint8_t k = 0; k < used; ++k) {
      const ArgKey& b = c->keys[k];
      if (b.tag != 0 && keys[k].tag != 0 && !(keys[k] == b)) return false;
    }
    return true;
  };
  uint32_t i = 0;
  while (i < size && !fits(slots[i])) ++i;
  if (i == size) return false;
  uint32_t j = i + 1;
  while (j < size && !fits(slots[j])) ++j;
  if (j < size && used < nkeys) {
    for (uint8_t k = used; k < nkeys; ++k) keys[k] = KeyOf(heap_, args_[k]);
    used = nkeys;
    if (!fits(slots[i])) {
      i = j;
      while (i < size && !fits(slots[i])) ++i;
      if (i == size) return false;
      j = i + 1;
    }
    while (j < size && !fits(slots[j])) ++j;
  }
  const uint64_t cut_b = cps_.size();
  if (j < size) {
    for (uint8_t k = used; k < nkeys; ++k) keys[k] = KeyOf(heap_, args_[k]);
    uint64_t block = SaveArgs(n);
    ChoicePoint& cp = PushCp(CpKind::kClauses);
    cp.args = block;
    cp.nargs = n;
    cp.pred = p;
    ClauseIter& it = cp.it;
    it.arr = arr;
    it.size = size;
    it.gen = gen;
    it.list = nullptr;
    it.list_size = 0;
    it.pos = j + 1;
    it.tail_start = 0;
    it.nkeys = nkeys;
    for (uint8_t k = 0; k < nkeys; ++k) it.keys[k] = keys[k];
    cp.pending = slots[j];
  }
  return TryClause(slots[i], cut_b, n);
}

bool Machine::ResolveClauses(Predicate* p, uint32_t n) {
  ClauseArray* arr = p->clauses.load(std::memory_order_acquire);
  if (arr == nullptr) {
    if (p->dynamic.load() || p->defined.load()) return false;
    return Unknown(p);
  }
  const uint32_t size = arr->size.load(std::memory_order_acquire);
  if (size == 0 && !p->dynamic.load() && !p->defined.load()) return Unknown(p);
  if (size <= 8) return ResolveFew(p, arr, size, n);
  ClauseIter it;
  it.arr = arr;
  it.size = size;
  it.gen = program_->generation();
  it.nkeys = static_cast<uint8_t>(n < kMaxIndexedArgs ? n : kMaxIndexedArgs);
  int first_bound = -1;
  int last_bound = -1;
  for (uint8_t k = 0; k < it.nkeys; ++k) {
    it.keys[k] = KeyOf(heap_, args_[k]);
    if (it.keys[k].tag != 0) {
      if (first_bound < 0) first_bound = k;
      last_bound = k;
    }
  }
  // Keys after the last bound one never reject a clause.
  it.nkeys = static_cast<uint8_t>(last_bound + 1);
  if (it.size > 8 && first_bound >= 0) {
    // The first bound argument's index; when its list is long, the shortest
    // list among the other bound arguments (indexes are built on first use).
    const ArgIndex* idx = program_->GetIndex(it.arr, first_bound);
    it.list = idx->Find(it.keys[first_bound], &it.list_size);
    uint32_t covered = idx->covered;
    for (uint8_t k = static_cast<uint8_t>(first_bound + 1); k < it.nkeys && it.list_size > 16;
         ++k) {
      if (it.keys[k].tag == 0) continue;
      const ArgIndex* other = program_->GetIndex(it.arr, k);
      uint32_t count = 0;
      const uint32_t* list = other->Find(it.keys[k], &count);
      if (count < it.list_size) {
        it.list = list;
        it.list_size = count;
        covered = other->covered;
      }
    }
    it.tail_start = covered < it.size ? covered : it.size;
  }
  Clause* c = NextCandidate(it);
  if (c == nullptr) return false;
  Clause* next = NextCandidate(it);
  uint64_t cut_b = cps_.size();
  if (next != nullptr) {
    uint64_t block = SaveArgs(n);
    ChoicePoint& cp = PushCp(CpKind::kClauses);
    cp.args = block;
    cp.nargs = n;
    cp.pred = p;
    cp.it = it;
    cp.pending = next;
  }
  return TryClause(c, cut_b, n);
}

bool Machine::UnifySlot(uint64_t env, uint32_t slot, Cell v) {
  const uint64_t idx = env + 1 + slot;
  if (heap_[idx].tag == kUnset) {
    heap_[idx] = Deref(v);
    return true;
  }
  return Unify(MakeRef(idx), v);
}

bool Machine::RunHeadOps(const Clause& c, uint64_t env) {
  const HeadOp* op = c.head_ops.get();
  const HeadOp* const end = op + c.num_head_ops;
  const Cell* cells = c.cells.data();
  uint32_t ai = 0;
  auto atomic = [&](Cell t, Cell v) {
    const Cell d = Deref(v);
    if (d.tag == kRef) {
      Bind(d.value, t);
      return true;
    }
    return d.tag == t.tag && d.value == t.value;
  };
  while (op < end) {
    switch (op->kind) {
      case kHInit:
        heap_[env + 1 + op->x] = Cell{0, 0, kUnset};
        ++op;
        break;
      case kHFirst:
        heap_[env + 1 + op->x] = Deref(args_[ai++]);
        ++op;
        break;
      case kHSlot:
        if (!UnifySlot(env, op->x, args_[ai++])) return false;
        ++op;
        break;
      case kHAtomic:
        if (!atomic(cells[op->x], args_[ai++])) return false;
        ++op;
        break;
      case kHTmpl:
        if (!UnifyHead(c, cells[op->x], args_[ai++], env)) return false;
        ++op;
        break;
      case kHStr: {
        const Cell f = cells[op->x];
        const uint32_t arity = f.aux;
        const HeadOp* sub = op + 1;
        op = sub + arity;
        const Cell d = Deref(args_[ai++]);
        if (d.tag == kStr) {
          const uint64_t s = d.value;
          if (heap_[s].value != f.value || heap_[s].aux != arity) return false;
          for (uint32_t j = 0; j < arity; ++j) {
            const Cell a = heap_[s + 1 + j];
            switch (sub[j].kind) {
              case kUFirst:
                heap_[env + 1 + sub[j].x] = Deref(a);
                break;
              case kUSlot:
                if (!UnifySlot(env, sub[j].x, a)) return false;
                break;
              case kUAtomic:
                if (!atomic(cells[sub[j].x], a)) return false;
                break;
              default:
                if (!UnifyHead(c, cells[sub[j].x], a, env)) return false;
                break;
            }
          }
        } else if (d.tag == kRef) {
          // Write mode: build the term; a first occurrence becomes a fresh
          // variable inside it.
          const uint64_t base = heap_.Grow(1 + arity);
          heap_[base] = f;
          for (uint32_t j = 0; j < arity; ++j) {
            const uint64_t at = base + 1 + j;
            switch (sub[j].kind) {
              case kUFirst:
                heap_[at] = MakeRef(at);
                heap_[env + 1 + sub[j].x] = MakeRef(at);
                break;
              case kUSlot:
                heap_[at] = SlotValue(env, sub[j].x);
                break;
              case kUAtomic:
                heap_[at] = cells[sub[j].x];
                break;
              default: {
                const Cell built = Build(c, cells[sub[j].x], env);
                heap_[at] = built;
                break;
              }
            }
          }
          Bind(d.value, MakeStrCell(base));
        } else {
          return false;
        }
        break;
      }
      default:
        return false;  // kU* never at the top level
    }
  }
  return true;
}

bool Machine::TryClause(Clause* c, uint64_t cut_b, uint32_t n) {
  uint64_t env = kNone;
  // The occurs check needs the generic unifier (it checks every binding).
  const HeadMode mode =
      program_->occurs_check.load(std::memory_order_relaxed) ? HeadMode::kGeneric : c->head_mode;
  if (c->num_vars > 0) {
    env = heap_.Grow(1 + c->num_vars);
    Cell* e = heap_.data() + env;
    e[0] = Cell{0, c->num_vars + 1, kFrame};
    // Head slots are set by the first occurrence's op (or kHInit); only the
    // body's own variables start unset.
    const uint32_t from = mode == HeadMode::kGeneric ? 0 : c->head_vars;
    for (uint32_t i = from; i < c->num_vars; ++i) e[1 + i] = Cell{0, 0, kUnset};
  }
  if (n > 0) {
    const Cell* head_args = &c->cells[c->head.value + 1];
    switch (mode) {
      case HeadMode::kSimple:
        for (uint32_t i = 0; i < n; ++i) {
          const Cell t = head_args[i];
          const Cell d = Deref(args_[i]);
          if (t.tag == kVarSlot) {
            heap_[env + 1 + t.value] = d;
          } else if (d.tag == kRef) {
            Bind(d.value, t);
          } else if (d.tag != t.tag || d.value != t.value) {
            return false;
          }
        }
        break;
      case HeadMode::kOps:
        if (!RunHeadOps(*c, env)) return false;
        break;
      case HeadMode::kGeneric:
        for (uint32_t i = 0; i < n; ++i) {
          if (!UnifyHead(*c, head_args[i], args_[i], env)) return false;
        }
        break;
    }
  }
  if (c->body.size() == 1) {
    // A one-goal body needs no frame: its goal is the next Step and a last
    // call, so it is kept in registers (app/3, nrev/2-style clauses).
    pend_clause_ = c;
    pend_env_ = env;
    pend_cut_b_ = cut_b;
  } else if (!c->body.empty()) {
    cont_ = PushFrame(kFrameBody, MakeRawCell(reinterpret_cast<uint64_t>(c)), 0, env, cont_, cut_b);
  }
  return true;
}

bool Machine::Step() {
  if (pend_clause_ != nullptr) {
    const Clause* clause = pend_clause_;
    pend_clause_ = nullptr;
    return RunBodyGoal(clause, clause->body[0], pend_env_, pend_cut_b_);
  }
  uint64_t f = cont_;
  const Cell hdr = heap_[f];
  uint64_t next = heap_[f + 4].tag == kRef ? heap_[f + 4].value : kNone;
  uint64_t cut_b = heap_[f + 5].value;
  if (hdr.value == kFrameGoal) {
    cont_ = next;
    return SolveGoalTerm(heap_[f + 1], cut_b);
  }
  const Clause* c = reinterpret_cast<const Clause*>(heap_[f + 1].value);
  uint64_t pc = heap_[f + 2].value;
  uint64_t env = heap_[f + 3].tag == kRef ? heap_[f + 3].value : kNone;
  const BodyGoal& g = c->body[pc];
  if (pc + 1 == c->body.size()) {
    cont_ = next;  // last call: the frame is no longer needed
  } else if (f >= ProtectedTop()) {
    heap_[f + 2].value = pc + 1;
  } else {
    cont_ = PushFrame(kFrameBody, heap_[f + 1], pc + 1, env, next, cut_b);
  }
  return RunBodyGoal(c, g, env, cut_b);
}

bool Machine::RunBodyGoal(const Clause* c, const BodyGoal& g, uint64_t env, uint64_t cut_b) {
  switch (g.kind) {
    case GoalKind::kCut:
      CutTo(cut_b);
      return true;
    case GoalKind::kTrue:
      return true;
    case GoalKind::kVar: {
      Cell v = heap_[env + 1 + g.term.value];
      if (v.tag == kUnset) {
        heap_[env + 1 + g.term.value] = MakeRef(env + 1 + g.term.value);
        v = MakeRef(env + 1 + g.term.value);
      }
      return SolveGoalTerm(v, cps_.size());
    }
    case GoalKind::kCall: {
      uint32_t n = g.term.tag == kStr ? c->cells[g.term.value].aux : 0;
      if (n == 2) {
        int op = g.pred->arith.load(std::memory_order_relaxed);
        if (op != 0) return CallArith(*c, g, env, op);
      }
      if (n > 0) LoadArgs(*c, g.term, env, n);
      return CallPred(g.pred, n, cut_b);
    }
  }
  return false;
}

Predicate* Machine::FindPred(AtomId name, uint32_t arity) {
  // Predicates are never removed from the program, so a found one stays valid.
  const uint64_t key = (uint64_t{name} << 32 | arity) + 1;  // 0 marks an empty entry
  PredCacheEntry& e = pred_cache_[(name * 31u + arity) % kPredCacheSize];
  if (e.key == key) return e.pred;
  Predicate* p = program_->Find(name, arity);
  if (p != nullptr) e = {key, p};
  return p;
}

bool Machine::SolveGoalTerm(Cell goal, uint64_t cut_b) {
  const WellKnownAtoms& A = Atoms();
  while (true) {
    Cell g = Deref(goal);
    if (g.tag == kRef) ThrowError(MakeAtomCell(A.instantiation_error), NewVar());
    if (g.tag == kAtom) {
      AtomId a = AtomOf(g);
      if (a == A.cut) {
        CutTo(cut_b);
        return true;
      }
      if (a == A.true_) return true;
      Predicate* p = FindPred(a, 0);
      if (p == nullptr) return Unknown(program_->Lookup(a, 0));
      return CallPred(p, 0, cut_b);
    }
    if (g.tag != kStr) {
      ThrowError(NewCompound(A.type_error, {MakeAtomCell(A.callable), g}), NewVar());
    }
    const Cell f = heap_[g.value];
    if (AtomOf(f) == A.comma && f.aux == 2) {
      // Check the whole conjunction is callable first (ISO: type_error on the conjunction).
      cont_ = PushFrame(kFrameGoal, heap_[g.value + 2], 0, kNone, cont_, cut_b);
      goal = heap_[g.value + 1];
      continue;
    }
    Predicate* p = FindPred(AtomOf(f), f.aux);
    if (p == nullptr) return Unknown(program_->Lookup(AtomOf(f), f.aux));
    uint32_t n = f.aux;
    if (args_.size() < n) args_.resize(n);
    for (uint32_t i = 0; i < n; ++i) args_[i] = heap_[g.value + 1 + i];
    return CallPred(p, n, cut_b);
  }
}

bool Machine::CallArith(const Clause& c, const BodyGoal& g, uint64_t env, int op) {
  // The bookkeeping of CallPred: an inference, limits, the error context.
  if (++inferences_ >= next_check_) CheckLimits();
  current_pred_ = g.pred;
  Cell lhs = c.cells[g.term.value + 1];
  Cell rhs = c.cells[g.term.value + 2];
  if (op == 1) {
    Num v = EvalTemplate(*this, c, rhs, env);
    Cell result = NumCell(v);
    switch (lhs.tag) {
      case kVarSlot:
        return Unify(SlotValue(env, lhs.value), result);
      case kInt:
      case kFloat:
      case kAtom:
        return SameCell(lhs, result);
      default:
        return Unify(Build(c, lhs, env), result);
    }
  }
  Num a = EvalTemplate(*this, c, lhs, env);
  Num b = EvalTemplate(*this, c, rhs, env);
  int r = CompareNum(a, b);
  switch (op) {
    case 2:
      return r == 0;
    case 3:
      return r != 0;
    case 4:
      return r < 0;
    case 5:
      return r > 0;
    case 6:
      return r <= 0;
    default:
      return r >= 0;
  }
}

void Machine::PushGoal(Cell goal, uint64_t cut_barrier) {
  cont_ = PushFrame(kFrameGoal, goal, 0, kNone, cont_, cut_barrier);
}

bool Machine::CallPred(Predicate* p, uint32_t n, uint64_t cut_b) {
  if (++inferences_ >= next_check_) CheckLimits();
  current_pred_ = p;
  int ctl = p->control.load(std::memory_order_relaxed);
  if (ctl != 0) return CallControl(ctl, n, cut_b);
  if (p->foreign.load(std::memory_order_relaxed)) return CallForeign(p, n);
  if (p->tabled.load(std::memory_order_relaxed)) return TabledCall(p, n);
  return ResolveClauses(p, n);
}

bool Machine::CallForeign(Predicate* p, uint32_t n) {
  if (p->det) {
    CallContext ctx(this, n);
    return p->det(ctx);
  }
  uint64_t block = SaveArgs(n);
  ChoicePoint& cp = PushCp(CpKind::kForeign);
  cp.args = block;
  cp.nargs = n;
  cp.pred = p;
  cp.state = std::make_unique<std::any>();
  size_t index = cps_.size() - 1;
  CallContext ctx(this, n);
  ctx.set_redo(true, cp.state.get());
  Outcome o = p->nondet(ctx);
  while (o == Outcome::kNext) {
    // Candidates that do not unify take no inference (sub_atom/5 on a long atom).
    PollWork(16);
    UndoTrail(cps_[index].trail_top);
    heap_.resize(cps_[index].heap_top);
    RestoreArgs(block, n);
    ctx.set_redo(false, cps_[index].state.get());
    o = p->nondet(ctx);
  }
  if (o == Outcome::kRetry) return true;
  // Pop our choicepoint (it is still the top: foreign code pushes none).
  if (cps_.size() == index + 1) PopCp();
  return o == Outcome::kTrue;
}

bool Machine::RetryForeign(ChoicePoint& cp) {
  RestoreArgs(cp.args, cp.nargs);
  current_pred_ = cp.pred;
  size_t index = cps_.size() - 1;
  CallContext ctx(this, cp.nargs);
  ctx.set_redo(false, cp.state.get());
  Predicate* p = cp.pred;
  Outcome o = p->nondet(ctx);
  while (o == Outcome::kNext) {
    PollWork(16);
    UndoTrail(cps_[index].trail_top);
    heap_.resize(cps_[index].heap_top);
    RestoreArgs(cps_[index].args, cps_[index].nargs);
    o = p->nondet(ctx);
  }
  if (o == Outcome::kRetry) return true;
  if (cps_.size() == index + 1) PopCp();
  return o == Outcome::kTrue;
}

Cell Machine::CallGoalFromArgs(uint32_t n, uint32_t /*extra*/) {
  // call(G, A1, ..., An-1): G with the extra arguments appended.
  Cell g = Deref(args_[0]);
  const WellKnownAtoms& A = Atoms();
  if (g.tag == kRef) ThrowError(MakeAtomCell(A.instantiation_error), NewVar());
  std::vector<Cell> all;
  AtomId name;
  if (g.tag == kAtom) {
    name = AtomOf(g);
  } else if (g.tag == kStr) {
    name = AtomOf(heap_[g.value]);
    for (uint32_t i = 0; i < heap_[g.value].aux; ++i) all.push_back(heap_[g.value + 1 + i]);
  } else {
    ThrowError(NewCompound(A.type_error, {MakeAtomCell(A.callable), g}), NewVar());
  }
  for (uint32_t i = 1; i < n; ++i) all.push_back(args_[i]);
  if (all.empty()) return MakeAtomCell(name);
  return NewCompound(name, all);
}

bool Machine::IfThenElse(Cell c, Cell t, Cell e, uint64_t cut_b, bool soft) {
  uint64_t k = cps_.size();
  ChoicePoint& cp = PushCp(CpKind::kGoal);
  cp.goal = e;
  cp.cut_b = cut_b;
  cont_ = PushFrame(kFrameGoal, t, 0, kNone, cont_, cut_b);
  Cell marker =
      NewCompound(Intern(soft ? "$softcut" : "$cut"), {MakeIntCell(static_cast<int64_t>(k))});
  cont_ = PushFrame(kFrameGoal, marker, 0, kNone, cont_, 0);
  return SolveGoalTerm(c, k + 1);
}

// Dispatches a control construct to its family: unification, branching
// (conjunction, disjunction, if-then-else, negation and friends), call/N,
// the markers the solver pushes for cuts and catch exits, catch/3, findall
// and tabling.
bool Machine::CallControl(int ctl, uint32_t n, uint64_t cut_b) {
  switch (ctl) {
    case kCtlTrue:
      return true;
    case kCtlFail:
      return false;
    case kCtlCut:
      CutTo(cut_b);
      return true;
    case kCtlUnify:
      return Unify(args_[0], args_[1]);
    case kCtlNotUnify:
      return NotUnifiable();
    case kCtlConj:
    case kCtlDisj:
    case kCtlIfThen:
    case kCtlSoftIf:
    case kCtlNot:
    case kCtlOnce:
    case kCtlIgnore:
    case kCtlForall:
      return CallBranch(ctl, cut_b);
    case kCtlCall:
      return CallMeta(n);
    case kCtlCutTo:
    case kCtlSoftCut:
    case kCtlCatchExit:
      RunMarker(ctl);
      return true;
    case kCtlCatch:
      return CallCatch(cut_b);
    case kCtlFindall:
    case kCtlFindall4:
      return CallFindall(n);
    case kCtlCollect:
      return CollectSolution();
    case kCtlTableAdd:
      return AddTableAnswer();
    case kCtlTableRun:
      return TableRun(args_[0]);
    default:
      return false;
  }
}

bool Machine::NotUnifiable() {
  // A barrier choicepoint makes every binding trailed, so all are undone.
  ChoicePoint& cp = PushCp(CpKind::kBarrier);
  uint64_t mark = cp.trail_top;
  uint64_t htop = cp.heap_top;
  bool u = Unify(args_[0], args_[1]);
  UndoTrail(mark);
  heap_.resize(htop);
  PopCp();
  return !u;
}

bool Machine::CallBranch(int ctl, uint64_t cut_b) {
  const WellKnownAtoms& A = Atoms();
  const Cell fail = MakeAtomCell(A.fail);
  const Cell succeed = MakeAtomCell(A.true_);
  switch (ctl) {
    case kCtlConj:
      cont_ = PushFrame(kFrameGoal, args_[1], 0, kNone, cont_, cut_b);
      return SolveGoalTerm(args_[0], cut_b);
    case kCtlDisj: {
      Cell a = Deref(args_[0]);
      Cell b = args_[1];
      if (a.tag == kStr && heap_[a.value].aux == 2) {
        AtomId name = AtomOf(heap_[a.value]);
        if (name == A.arrow)
          return IfThenElse(heap_[a.value + 1], heap_[a.value + 2], b, cut_b, false);
        if (name == A.soft_arrow)
          return IfThenElse(heap_[a.value + 1], heap_[a.value + 2], b, cut_b, true);
      }
      ChoicePoint& cp = PushCp(CpKind::kGoal);
      cp.goal = b;
      cp.cut_b = cut_b;
      return SolveGoalTerm(a, cut_b);
    }
    case kCtlIfThen:
      return IfThenElse(args_[0], args_[1], fail, cut_b, false);
    case kCtlSoftIf:
      return IfThenElse(args_[0], args_[1], fail, cut_b, true);
    case kCtlNot:
      CheckBody(args_[0]);
      return IfThenElse(args_[0], fail, succeed, cut_b, false);
    case kCtlOnce:
      CheckBody(args_[0]);
      return IfThenElse(args_[0], succeed, fail, cut_b, false);
    case kCtlIgnore:
      CheckBody(args_[0]);
      return IfThenElse(args_[0], succeed, succeed, cut_b, false);
    default: {  // kCtlForall: \+ (C, \+ A)
      Cell inner = NewCompound(A.neg, {args_[1]});
      Cell conj = NewCompound(A.comma, {args_[0], inner});
      return IfThenElse(conj, fail, succeed, cps_.size(), false);
    }
  }
}

bool Machine::CallMeta(uint32_t n) {
  const WellKnownAtoms& A = Atoms();
  Cell goal = n == 1 ? args_[0] : CallGoalFromArgs(n, 0);
  Cell g = Deref(goal);
  if (g.tag == kInt || g.tag == kFloat || g.tag == kString) {
    ThrowError(NewCompound(A.type_error, {MakeAtomCell(A.callable), g}), NewVar());
  }
  CheckBody(goal);
  return SolveGoalTerm(goal, cps_.size());
}

void Machine::RunMarker(int ctl) {
  uint64_t k = static_cast<uint64_t>(IntOf(Deref(args_[0])));
  if (ctl == kCtlCutTo) {
    CutTo(k);
  } else if (ctl == kCtlSoftCut) {
    if (k + 1 == cps_.size()) {
      PopCp();
    } else if (k < cps_.size()) {
      cps_[k].kind = CpKind::kDead;
    }
  } else if (k + 1 == cps_.size()) {  // kCtlCatchExit: the goal left no choicepoint
    PopCp();
  } else if (k < cps_.size()) {
    // The catch frame is inactive until backtracking re-enters its goal.
    cps_[k].active = false;
    ChoicePoint& r = PushCp(CpKind::kCatchReactivate);
    r.aux = k;
  }
}

bool Machine::CallCatch(uint64_t cut_b) {
  CheckBody(args_[0]);
  uint64_t block = SaveArgs(3);
  uint64_t k = cps_.size();
  ChoicePoint& cp = PushCp(CpKind::kCatch);
  cp.args = block;
  cp.nargs = 3;
  cp.cut_b = cut_b;
  Cell marker = NewCompound(Intern("$catch_exit"), {MakeIntCell(static_cast<int64_t>(k))});
  cont_ = PushFrame(kFrameGoal, marker, 0, kNone, cont_, 0);
  return SolveGoalTerm(heap_[block + 1], k + 1);
}

bool Machine::CallFindall(uint32_t n) {
  CheckBody(args_[1]);
  size_t id = collectors_.size();
  collectors_.push_back(std::move(spare_collector_));
  spare_collector_ = Collector();
  uint64_t block = SaveArgs(n);
  ChoicePoint& cp = PushCp(CpKind::kFindall);
  cp.args = block;
  cp.nargs = n;
  cp.aux = id;
  Cell marker =
      NewCompound(Intern("$fa_collect"), {MakeIntCell(static_cast<int64_t>(id)), heap_[block + 1]});
  cont_ = PushFrame(kFrameGoal, marker, 0, kNone, kNone, 0);
  return SolveGoalTerm(heap_[block + 2], cps_.size());
}

bool Machine::CollectSolution() {
  size_t id = static_cast<size_t>(IntOf(Deref(args_[0])));
  Collector& col = collectors_[id];
  col.roots.push_back(CopyTermInto(heap_, args_[1], col.store));
  if (UsedBytes() > options_.limits.max_memory_bytes) ThrowResource(Atoms().memory);
  return false;  // on to the next solution
}

bool Table::InsertKey(std::string_view variant) {
  auto key_at = [&](size_t k) {
    const size_t begin = k == 0 ? 0 : key_ends[k - 1];
    return std::string_view(key_arena).substr(begin, key_ends[k] - begin);
  };
  const std::hash<std::string_view> hash;
  if ((key_ends.size() + 1) * 2 > slots.size()) {
    std::vector<uint32_t> grown(std::max<size_t>(16, slots.size() * 2), 0);
    const size_t mask = grown.size() - 1;
    for (size_t k = 0; k < key_ends.size(); ++k) {
      size_t i = hash(key_at(k)) & mask;
      while (grown[i] != 0) i = (i + 1) & mask;
      grown[i] = static_cast<uint32_t>(k + 1);
    }
    slots.swap(grown);
  }
  const size_t mask = slots.size() - 1;
  size_t i = hash(variant) & mask;
  for (; slots[i] != 0; i = (i + 1) & mask)
    if (key_at(slots[i] - 1) == variant) return false;
  key_arena.append(variant);
  key_ends.push_back(key_arena.size());
  slots[i] = static_cast<uint32_t>(key_ends.size());
  return true;
}

bool Machine::AddTableAnswer() {
  size_t id = static_cast<size_t>(IntOf(Deref(args_[0])));
  Table& t = *tables_[id];
  // The variant key, its hash and a copy per answer: more than an
  // inference costs, so this polls as well (every 64 answers at most).
  PollWork(64);
  variant_key_.clear();
  VariantKey(heap_, args_[1], variant_key_);
  if (t.InsertKey(variant_key_)) {
    const size_t before = t.store.size();
    t.answers.push_back(CopyTermInto(heap_, args_[1], t.store));
    ++table_answers_;
    // The cells, the key, its end and its index slots.
    table_bytes_ += (t.store.size() - before + 1) * sizeof(Cell) + variant_key_.size() + 16;
    if (UsedBytes() > options_.limits.max_memory_bytes) ThrowResource(Atoms().memory);
  }
  return false;  // on to the next answer
}

// --- tabling ------------------------------------------------------------------

bool Machine::TableRun(Cell goal) {
  Cell g = Deref(goal);
  Predicate* p;
  uint32_t n = 0;
  if (g.tag == kAtom) {
    p = program_->Lookup(AtomOf(g), 0);
  } else {
    n = heap_[g.value].aux;
    p = program_->Lookup(AtomOf(heap_[g.value]), n);
    for (uint32_t i = 0; i < n; ++i) args_[i] = heap_[g.value + 1 + i];
  }
  return ResolveClauses(p, n);
}

bool Machine::ConsumeTable(size_t id, uint64_t goal_block, uint32_t start) {
  Table& t = *tables_[id];
  if (start >= t.answers.size()) return false;
  bool more = start + 1 < t.answers.size() || t.state != Table::kComplete;
  if (more) {
    ChoicePoint& cp = PushCp(CpKind::kTableAnswers);
    cp.aux = id;
    cp.args = goal_block;
    cp.pos = start + 1;
  }
  Cell answer = CopyTermInto(t.store, t.answers[start], heap_);
  return Unify(heap_[goal_block + 1], answer);
}

bool Machine::TabledCall(Predicate* p, uint32_t n) {
  Cell goal = n == 0 ? MakeAtomCell(p->name) : [&] {
    uint64_t base = heap_.size();
    heap_.push_back(MakeFunctorCell(p->name, n));
    for (uint32_t i = 0; i < n; ++i) heap_.push_back(args_[i]);
    return MakeStrCell(base);
  }();
  std::string key;
  VariantKey(heap_, goal, key);
  uint64_t block = heap_.size();
  heap_.push_back(Cell{0, 2, kFrame});
  heap_.push_back(goal);
  auto found = table_index_.find(key);
  size_t id;
  if (found != table_index_.end()) {
    id = found->second;
    Table& t = *tables_[id];
    if (t.state == Table::kComplete) return ConsumeTable(id, block, 0);
    if (t.state == Table::kEvaluating) {
      // A recursive variant call: consume the answers found so far; every
      // table evaluated above it now depends on it.
      for (size_t i = table_stack_.size(); i-- > 0;) {
        PollWork();
        if (table_stack_[i] == id) break;
        tables_[table_stack_[i]]->depends_on_older = true;
      }
      return ConsumeTable(id, block, 0);
    }
    // Incomplete: evaluate again, starting from its answers.
  } else {
    id = tables_.size();
    tables_.push_back(std::make_unique<Table>());
    tables_.back()->key = key;
    table_index_.emplace(std::move(key), id);
  }
  Table& t = *tables_[id];
  t.state = Table::kEvaluating;
  t.depends_on_older = false;
  table_stack_.push_back(id);
  ChoicePoint& cp = PushCp(CpKind::kTableIter);
  cp.aux = id;
  cp.args = block;
  cp.gen = table_answers_;
  Cell marker = NewCompound(Intern("$tbl_add"), {MakeIntCell(static_cast<int64_t>(id)), goal});
  cont_ = PushFrame(kFrameGoal, marker, 0, kNone, kNone, 0);
  return TableRun(goal);
}

// --- backtracking and exceptions ------------------------------------------------

bool Machine::Backtrack() {
  pend_clause_ = nullptr;
  while (true) {
    if (cps_.empty()) return false;
    ChoicePoint& cp = cps_.back();
    UndoTrail(cp.trail_top);
    heap_.resize(cp.heap_top);
    cont_ = cp.cont;
    switch (cp.kind) {
      case CpKind::kClauses: {
        Clause* c = cp.pending;
        uint32_t n = cp.nargs;
        RestoreArgs(cp.args, n);
        uint64_t cut_b = cps_.size() - 1;
        Clause* next = NextCandidate(cp.it);
        if (next != nullptr) {
          cp.pending = next;
        } else {
          cps_.pop_back();
        }
        if (++inferences_ >= next_check_) CheckLimits();
        if (TryClause(c, cut_b, n)) return true;
        continue;
      }
      case CpKind::kGoal: {
        Cell g = cp.goal;
        uint64_t cut_b = cp.cut_b;
        cps_.pop_back();
        if (SolveGoalTerm(g, cut_b)) return true;
        continue;
      }
      case CpKind::kForeign:
        if (RetryForeign(cp)) return true;
        continue;
      case CpKind::kCatch:
      case CpKind::kDead:
      case CpKind::kBarrier:
        cps_.pop_back();
        continue;
      case CpKind::kCatchReactivate: {
        uint64_t k = cp.aux;
        cps_.pop_back();
        if (k < cps_.size()) cps_[k].active = true;
        continue;
      }
      case CpKind::kFindall:
        if (FinishFindall(cp)) return true;
        continue;
      case CpKind::kTableIter:
        if (NextTableIteration(cp)) return true;
        continue;
      case CpKind::kTableAnswers:
        if (NextTableAnswer(cp)) return true;
        continue;
    }
  }
}

bool Machine::FinishFindall(ChoicePoint& cp) {
  size_t id = cp.aux;
  uint64_t block = cp.args;
  uint32_t n = cp.nargs;
  Collector col = std::move(collectors_[id]);
  collectors_.pop_back();
  cps_.pop_back();
  std::vector<Cell>& items = findall_items_;
  items.clear();
  items.reserve(col.roots.size());
  for (const Cell& r : col.roots) items.push_back(CopyTermInto(col.store, r, heap_));
  Cell tail = n == 4 ? heap_[block + 4] : MakeAtomCell(Atoms().nil);
  Cell list = NewList(items, tail);
  col.store.clear();
  col.roots.clear();
  if (col.store.capacity() > spare_collector_.store.capacity()) spare_collector_ = std::move(col);
  return Unify(heap_[block + 3], list);
}

bool Machine::NextTableIteration(ChoicePoint& cp) {
  size_t id = cp.aux;
  uint64_t block = cp.args;
  Table& t = *tables_[id];
  if (table_answers_ != cp.gen) {
    // New answers somewhere: run the table's clauses once more.
    cp.gen = table_answers_;
    Cell goal = heap_[block + 1];
    Cell marker = NewCompound(Intern("$tbl_add"), {MakeIntCell(static_cast<int64_t>(id)), goal});
    cont_ = PushFrame(kFrameGoal, marker, 0, kNone, kNone, 0);
    return TableRun(goal);
  }
  // Fixpoint for this table.
  cont_ = cp.cont;
  cps_.pop_back();
  if (!table_stack_.empty()) table_stack_.pop_back();
  if (t.depends_on_older && !table_stack_.empty()) {
    t.state = Table::kIncomplete;
  } else {
    t.state = Table::kComplete;
    // Once per completed table over every later one: 20,000 nested tables
    // (a right-recursive chain) make this seconds of work in one step.
    for (size_t j = id + 1; j < tables_.size(); ++j) {
      PollWork();
      if (tables_[j]->state == Table::kIncomplete) tables_[j]->state = Table::kComplete;
    }
  }
  return ConsumeTable(id, block, 0);
}

bool Machine::NextTableAnswer(ChoicePoint& cp) {
  size_t id = cp.aux;
  uint64_t block = cp.args;
  uint32_t i = cp.pos;
  Table& t = *tables_[id];
  if (i >= t.answers.size()) {
    cps_.pop_back();
    return false;
  }
  if (i + 1 >= t.answers.size() && t.state == Table::kComplete) {
    cps_.pop_back();
  } else {
    cp.pos = i + 1;
  }
  // A fixpoint iteration returns every answer so far without an inference
  // of its own; each answer is a copy: a poll every 64 answers at most.
  PollWork(64);
  Cell answer = CopyTermInto(t.store, t.answers[i], heap_);
  return Unify(heap_[block + 1], answer);
}

bool Machine::HandleThrow() {
  pend_clause_ = nullptr;
  if (halted()) return false;
  while (!cps_.empty()) {
    ChoicePoint& cp = cps_.back();
    if (cp.kind == CpKind::kCatch && cp.active) {
      UndoTrail(cp.trail_top);
      heap_.resize(cp.heap_top);
      Cell ball = CopyTermInto(ball_store_, ball_root_, heap_);
      uint64_t block = cp.args;
      if (Unify(heap_[block + 2], ball)) {
        cont_ = cp.cont;
        cps_.pop_back();
        cont_ = PushFrame(kFrameGoal, NewCompound(Atoms().call, {heap_[block + 3]}), 0, kNone,
                          cont_, cps_.size());
        return true;
      }
      UndoTrail(cp.trail_top);
      heap_.resize(cp.heap_top);
    }
    PopCp();
  }
  return false;
}

void Machine::ThrowBall(Cell ball) {
  ball_store_.clear();
  ball_root_ = CopyTermInto(heap_, ball, ball_store_);
  throw PrologThrow{};
}

Cell Machine::ContextTerm() {
  if (current_pred_ == nullptr) return NewVar();
  Cell pi = NewCompound(Atoms().slash,
                        {MakeAtomCell(current_pred_->name), MakeIntCell(current_pred_->arity)});
  return NewCompound(Atoms().context, {pi, NewVar()});
}

void Machine::ThrowError(Cell formal, Cell context) {
  Cell ctx = Deref(context);
  if (ctx.tag == kRef) ctx = ContextTerm();
  ThrowBall(NewCompound(Atoms().error, {formal, ctx}));
}

void Machine::ThrowResource(AtomId what) {
  // Grace so that a handler can run: a little more budget after each error.
  if (what == Atoms().inferences) max_inferences_ = inferences_ + 100000;
  if (what == Atoms().time)
    deadline_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  // The ball error(resource_error(What), context(Name/Arity, _)) is built
  // in the ball store, not on the heap: a limit often strikes a heap at its
  // capacity, and growing a heap of hundreds of MB (copy and page faults) to
  // hold a few cells took 100-250 ms past the limit.
  const WellKnownAtoms& A = Atoms();
  Store& b = ball_store_;
  b.clear();
  const uint64_t formal = b.size();
  b.push_back(MakeFunctorCell(A.resource_error, 1));
  b.push_back(MakeAtomCell(what));
  uint64_t pi = kNone;
  if (current_pred_ != nullptr) {
    pi = b.size();
    b.push_back(MakeFunctorCell(A.slash, 2));
    b.push_back(MakeAtomCell(current_pred_->name));
    b.push_back(MakeIntCell(current_pred_->arity));
  }
  uint64_t ctx = b.size();
  if (pi != kNone) {
    b.push_back(MakeFunctorCell(A.context, 2));
    b.push_back(MakeStrCell(pi));
    b.push_back(MakeRef(ctx + 2));
  } else {
    b.push_back(MakeRef(ctx));
  }
  ball_root_ = MakeStrCell(b.size());
  b.push_back(MakeFunctorCell(A.error, 2));
  b.push_back(MakeStrCell(formal));
  b.push_back(pi != kNone ? MakeStrCell(ctx) : MakeRef(ctx));
  throw PrologThrow{};
}

void Machine::CheckLimits() {
  next_check_ = inferences_ + 4096;
  const WellKnownAtoms& A = Atoms();
  if (max_inferences_ != 0 && inferences_ > max_inferences_) ThrowResource(A.inferences);
  if (options_.limits.cancel != nullptr &&
      options_.limits.cancel->load(std::memory_order_relaxed)) {
    ThrowResource(A.cancelled);
  }
  if (has_deadline_ && std::chrono::steady_clock::now() > deadline_) ThrowResource(A.time);
  // Over the memory budget: collect (and maybe raise) at the next goal boundary.
  if (UsedBytes() > options_.limits.max_memory_bytes) gc_threshold_ = 0;
}

void Machine::CheckMemory() {
  // Runs right after a collection. Live data may fill three quarters of the
  // budget; the last quarter is the collector's headroom. Raising only when
  // live data passes the whole budget would make a goal whose data grows
  // towards it collect every few thousand inferences (each collection scans
  // every live cell), so it would run into its time limit instead.
  const size_t limit = options_.limits.max_memory_bytes;
  if (UsedBytes() > limit - limit / 4) ThrowResource(Atoms().memory);
}

Machine::RunResult Machine::Run() {
  if (done_) return RunResult::kFalse;
  // Long copies (copy_term, findall, assert, balls) poll this query's limits.
  struct PollScope {
    LimitPoll saved;
    Machine* m;
    AtomScopeGuard atoms;  // atoms made here are this query's (freed with it unless kept)
    explicit PollScope(Machine* machine)
        : saved(ThreadLimitPoll()), m(machine), atoms(&machine->atom_scope_) {
      ThreadLimitPoll() = {
          [](void* ctx) { static_cast<Machine*>(ctx)->PollLimits(); }, m,
          [](void* ctx, size_t bytes) { static_cast<Machine*>(ctx)->Charge(bytes); }, 0};
      m->atom_bytes_mark_ = ThreadAtomBytes();
    }
    ~PollScope() {
      ThreadLimitPoll() = saved;
      // Atoms made in this Run() stay charged (a later Next() may run on another thread).
      m->program_bytes_ += static_cast<size_t>(ThreadAtomBytes() - m->atom_bytes_mark_);
      m->atom_bytes_mark_ = ThreadAtomBytes();
    }
  } poll_scope(this);
  bool backtrack = started_;
  started_ = true;
  while (true) {
    try {
      if (backtrack) {
        backtrack = false;
        if (!Backtrack()) {
          done_ = true;
          Flush();
          return RunResult::kFalse;
        }
      }
      while (true) {
        if (cont_ == kNone && pend_clause_ == nullptr) {
          Flush();
          return RunResult::kTrue;
        }
        if (heap_.size() > gc_threshold_) {
          // Collecting a large heap takes long and cannot stop half-way: not
          // for a query already past its time. Memory is judged after the
          // collection (CheckMemory): a heap over the budget may be mostly
          // garbage, as the frames of `repeat, fail` are.
          PollDeadline();
          Collect();
          CheckMemory();
          // A collection of a large heap takes a while: the deadline may have passed in it.
          PollDeadline();
        }
        if (!Step()) {
          if (!Backtrack()) {
            done_ = true;
            Flush();
            return RunResult::kFalse;
          }
        }
      }
    } catch (const PrologThrow&) {
      if (!HandleThrow()) {
        done_ = true;
        Flush();
        return RunResult::kError;
      }
    } catch (const std::bad_alloc&) {
      // Out of memory in C++ containers: unwind (which frees the heap) and
      // report resource_error(memory).
      if (!RaiseInternal(Atoms().resource_error, Atoms().memory)) return RunResult::kError;
    } catch (const std::exception& e) {
      // A C++ exception from a foreign predicate becomes a Prolog error.
      if (!RaiseInternal(Atoms().system_error, Intern(e.what()))) return RunResult::kError;
    }
  }
}

bool Machine::RaiseInternal(AtomId formal, AtomId what) {
  ball_store_.clear();
  ball_store_.push_back(MakeFunctorCell(formal, 1));
  ball_store_.push_back(MakeAtomCell(what));
  ball_store_.push_back(MakeFunctorCell(Atoms().error, 2));
  ball_store_.push_back(MakeStrCell(0));
  ball_store_.push_back(MakeRef(4));
  ball_root_ = MakeStrCell(2);
  if (HandleThrow()) return true;
  done_ = true;
  Flush();
  return false;
}

// --- output -----------------------------------------------------------------------

void Machine::Write(std::string_view text) {
  if (captures_.empty() && redirect_) {
    redirect_(text);
    return;
  }
  WriteUser(text);
}

void Machine::WriteUser(std::string_view text) {
  if (!captures_.empty()) {
    // A capture (with_output_to, format/3) holds what it got: a budget item.
    Charge(text.size());
    captures_.back().append(text);
    return;
  }
  out_buf_.append(text);
  if (out_buf_.size() > 8192) Flush();
}

std::vector<std::pair<const Clause*, uint64_t>> Machine::ClauseFrames() const {
  std::vector<std::pair<const Clause*, uint64_t>> out;
  for (uint64_t f = cont_; f != kNone && f < heap_.size();) {
    if (heap_[f].value == kFrameBody) {
      const auto* c = reinterpret_cast<const Clause*>(heap_[f + 1].value);
      out.emplace_back(c, heap_[f + 3].tag == kRef ? heap_[f + 3].value : kNone);
    }
    f = heap_[f + 4].tag == kRef ? heap_[f + 4].value : kNone;
  }
  return out;
}

void Machine::Flush() {
  if (out_buf_.empty()) return;
  std::ostream& os = options_.output ? *options_.output : std::cout;
  os.write(out_buf_.data(), static_cast<std::streamsize>(out_buf_.size()));
  os.flush();
  out_buf_.clear();
}

std::string Machine::TermText(Cell t, const WriteOptions& o) const {
  std::string out;
  WriteTerm(out, heap_, t, o, program_->ops());
  return out;
}

ReadOptions Machine::read_options() const {
  ReadOptions r;
  r.double_quotes = program_->double_quotes.load();
  return r;
}

}  // namespace somkb::engine::internal
