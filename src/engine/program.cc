// SPDX-License-Identifier: BSD-3-Clause
#include "engine/program.h"

#include <algorithm>
#include <unordered_map>

#include "engine/atom_table.h"
#include "engine/term_copy.h"
#include "engine/writer.h"

namespace somkb::engine::internal {
namespace {

uint64_t PredKey(AtomId name, uint32_t arity) { return (uint64_t{name} << 32) | arity; }

ArgKey TemplateKey(const std::vector<Cell>& cells, Cell c) { return KeyOfCell(cells, c); }

}  // namespace

Program::Program() = default;

Program::~Program() {
  for (auto& [key, p] : preds_) {
    ClauseArray* arr = p->clauses.load();
    if (arr != nullptr) {
      uint32_t n = arr->size.load();
      for (uint32_t i = 0; i < n; ++i) delete arr->slots[i];
      delete arr;
    }
  }
  for (Retired& r : retired_) {
    for (Clause* c : r.clauses) delete c;
    delete r.arr;
  }
}

Predicate* Program::Lookup(AtomId name, uint32_t arity) {
  uint64_t key = PredKey(name, arity);
  {
    std::shared_lock lock(preds_mu_);
    auto it = preds_.find(key);
    if (it != preds_.end()) return it->second.get();
  }
  std::unique_lock lock(preds_mu_);
  auto& slot = preds_[key];
  if (!slot) {
    PinAtom(name);
    slot = std::make_unique<Predicate>();
    slot->name = name;
    slot->arity = arity;
  }
  return slot.get();
}

Predicate* Program::Find(AtomId name, uint32_t arity) const {
  std::shared_lock lock(preds_mu_);
  auto it = preds_.find(PredKey(name, arity));
  return it == preds_.end() ? nullptr : it->second.get();
}

std::vector<Predicate*> Program::AllPredicates() const {
  std::shared_lock lock(preds_mu_);
  std::vector<Predicate*> out;
  for (const auto& [k, p] : preds_) out.push_back(p.get());
  return out;
}

namespace {

// Compiles the head into Clause::head_ops, in the order TryClause runs
// them, noting which slots' first occurrence is inside a nested term.
void CompileHead(Clause& c) {
  c.head_mode = HeadMode::kSimple;
  if (c.head.tag != kStr) return;
  const std::vector<Cell>& cells = c.cells;
  std::vector<bool> seen(c.head_vars, false);
  std::vector<HeadOp> init;
  std::vector<HeadOp> ops;
  auto atomic = [](const Cell& x) { return x.tag == kAtom || x.tag == kInt || x.tag == kFloat; };
  // A nested term's variables seen for the first time start unset.
  auto nested = [&](uint64_t at) {
    std::vector<uint64_t> stack{at};
    while (!stack.empty()) {
      const Cell x = cells[stack.back()];
      stack.pop_back();
      if (x.tag == kVarSlot) {
        if (!seen[x.value]) {
          seen[x.value] = true;
          init.push_back({kHInit, static_cast<uint32_t>(x.value)});
        }
      } else if (x.tag == kStr) {
        const uint32_t n = cells[x.value].aux;
        for (uint32_t i = n; i-- > 0;) stack.push_back(x.value + 1 + i);
      }
    }
  };
  auto var = [&](const Cell& x, HeadOpKind first, HeadOpKind later) {
    const uint32_t slot = static_cast<uint32_t>(x.value);
    if (seen[slot]) return HeadOp{later, slot};
    seen[slot] = true;
    return HeadOp{first, slot};
  };
  const uint32_t arity = cells[c.head.value].aux;
  bool simple = true;
  for (uint32_t i = 0; i < arity; ++i) {
    const uint64_t at = c.head.value + 1 + i;
    const Cell a = cells[at];
    const uint32_t x = static_cast<uint32_t>(at);
    if (a.tag == kVarSlot) {
      ops.push_back(var(a, kHFirst, kHSlot));
      simple = simple && ops.back().kind == kHFirst;
    } else if (atomic(a)) {
      ops.push_back({kHAtomic, x});
    } else if (a.tag == kStr) {
      simple = false;
      ops.push_back({kHStr, static_cast<uint32_t>(a.value)});
      const uint32_t n = cells[a.value].aux;
      for (uint32_t j = 0; j < n; ++j) {
        const uint64_t sub_at = a.value + 1 + j;
        const Cell sub = cells[sub_at];
        if (sub.tag == kVarSlot) {
          ops.push_back(var(sub, kUFirst, kUSlot));
        } else if (atomic(sub)) {
          ops.push_back({kUAtomic, static_cast<uint32_t>(sub_at)});
        } else {
          nested(sub_at);
          ops.push_back({kUTmpl, static_cast<uint32_t>(sub_at)});
        }
      }
    } else {
      simple = false;
      nested(at);
      ops.push_back({kHTmpl, x});
    }
  }
  if (simple) return;
  c.head_mode = HeadMode::kOps;
  c.num_head_ops = static_cast<uint32_t>(init.size() + ops.size());
  c.head_ops = std::make_unique<HeadOp[]>(c.num_head_ops);
  std::copy(init.begin(), init.end(), c.head_ops.get());
  std::copy(ops.begin(), ops.end(), c.head_ops.get() + init.size());
}

}  // namespace

// Copies Head :- Body from `s` into a new clause, numbering its variables
// (explicit stack: the depth of the term does not grow the C++ stack);
// nullptr if the term is cyclic.
namespace {

std::unique_ptr<Clause> CopyClause(const Store& s, Cell head, Cell body) {
  const WellKnownAtoms& A = Atoms();
  auto clause = std::make_unique<Clause>();
  std::unordered_map<uint64_t, uint32_t> var_slots;
  std::vector<Cell>& cells = clause->cells;
  struct Item {
    Cell c;
    uint64_t slot;
  };
  std::vector<Item> stack;
  auto copy_one = [&](Cell c) -> Cell {
    c = Deref(s, c);
    switch (c.tag) {
      case kRef: {
        auto [it, inserted] = var_slots.emplace(c.value, static_cast<uint32_t>(var_slots.size()));
        return Cell{it->second, 0, kVarSlot};
      }
      case kStr: {
        Cell f = s[c.value];
        uint64_t base = cells.size();
        cells.push_back(f);
        cells.resize(base + 1 + f.aux);
        for (uint32_t i = f.aux; i-- > 0;) stack.push_back({s[c.value + 1 + i], base + 1 + i});
        return MakeStrCell(base);
      }
      case kString: {
        Cell h = s[c.value];
        uint64_t base = cells.size();
        size_t n = StringBlockSize(h.aux);
        for (size_t i = 0; i < n; ++i) cells.push_back(s[c.value + i]);
        return Cell{base, 0, kString};
      }
      default:
        return c;
    }
  };
  // A clause of a tree has fewer cells than `s`: past that, check once that
  // the term is not cyclic (its copy would never end).
  size_t check_at = s.size() + 64;
  bool cyclic = false;
  auto copy = [&](Cell c) {
    Cell root = copy_one(c);
    while (!stack.empty() && !cyclic) {
      if (cells.size() > check_at) {
        cyclic = !IsAcyclic(s, head) || !IsAcyclic(s, body);
        check_at = SIZE_MAX;
      }
      Item it = stack.back();
      stack.pop_back();
      Cell v = copy_one(it.c);
      cells[it.slot] = v;
    }
    return root;
  };
  clause->head = copy(head);
  clause->head_vars = static_cast<uint32_t>(var_slots.size());
  clause->body_term = copy(body);
  if (clause->body_term.tag == kVarSlot) {
    // A variable body is stored as call(X) (ISO 7.6.2), so clause/2 returns call(X).
    uint64_t base = cells.size();
    cells.push_back(MakeFunctorCell(A.call, 1));
    cells.push_back(clause->body_term);
    clause->body_term = MakeStrCell(base);
  }
  clause->num_vars = static_cast<uint32_t>(var_slots.size());
  if (cyclic) return nullptr;
  return clause;
}

}  // namespace

// Flattens the clause's body conjunction into BodyGoals; false if a goal is
// not callable.
bool Program::CompileBody(Clause& clause) {
  const WellKnownAtoms& A = Atoms();
  const std::vector<Cell>& cells = clause.cells;
  std::vector<Cell> todo{clause.body_term};
  while (!todo.empty()) {
    Cell g = todo.back();
    todo.pop_back();
    if (g.tag == kStr && AtomOf(cells[g.value]) == A.comma && cells[g.value].aux == 2) {
      todo.push_back(cells[g.value + 2]);
      todo.push_back(cells[g.value + 1]);
      continue;
    }
    BodyGoal bg;
    bg.term = g;
    if (g.tag == kVarSlot) {
      bg.kind = GoalKind::kVar;
    } else if (g.tag == kAtom && AtomOf(g) == A.cut) {
      bg.kind = GoalKind::kCut;
    } else if (g.tag == kAtom && AtomOf(g) == A.true_) {
      continue;
    } else if (g.tag == kAtom) {
      bg.pred = Lookup(AtomOf(g), 0);
    } else if (g.tag == kStr) {
      bg.pred = Lookup(AtomOf(cells[g.value]), cells[g.value].aux);
    } else {
      return false;
    }
    clause.body.push_back(bg);
  }

  return true;
}

// Publishes clause c of p (takes ownership) at the end or the front of its
// array; readers' snapshots stay valid (see the thread-safety note in program.h).
void Program::InstallClause(
    Predicate* p, Clause* c, bool at_end, bool from_consult, ConsultState* consult) {
  std::lock_guard<std::mutex> lock(db_mutex_);
  if (from_consult && consult != nullptr) {
    if (p->library.load() && consult->file.rfind("library/", 0) != 0) {
      // A user definition replaces the bundled library's.
      EraseAll(p);
      p->library.store(false);
    }
    if (consult->file.rfind("library/", 0) == 0) p->library.store(true);
    if (consult->module_file && !consult->seen.count(p) && !p->dynamic.load() && !p->multifile) {
      ClauseArray* old = p->clauses.load(std::memory_order_acquire);
      if (old != nullptr && old->live > 0) {
        EraseAll(p);
        consult->replaced_static.push_back(p);
      }
    }
    if (!consult->seen.count(p)) {
      consult->seen[p] = true;
      file_preds[consult->file].push_back(p);
    }
    consult->last_pred = p;
  }
  p->defined.store(true);
  ClauseArray* arr = p->clauses.load(std::memory_order_acquire);
  uint32_t size = arr ? arr->size.load(std::memory_order_relaxed) : 0;
  if (at_end && arr != nullptr && size < arr->capacity) {
    arr->slots[size] = c;
    arr->size.store(size + 1, std::memory_order_release);
    arr->live++;
    return;
  }
  uint32_t live = arr ? arr->live : 0;
  auto* fresh = new ClauseArray(std::max<uint32_t>(4, (live + 1) * 2));
  uint32_t n = 0;
  std::vector<Clause*> erased;
  if (!at_end) fresh->slots[n++] = c;
  for (uint32_t i = 0; i < size; ++i) {
    Clause* old = arr->slots[i];
    if (old->erased_at.load() == UINT64_MAX) {
      fresh->slots[n++] = old;
    } else {
      erased.push_back(old);
    }
  }
  if (at_end) fresh->slots[n++] = c;
  fresh->live = n;
  fresh->size.store(n, std::memory_order_release);
  p->clauses.store(fresh, std::memory_order_release);
  if (arr != nullptr) Retire(arr, std::move(erased));
}

ClauseError Program::AddClause(
    const Store& s, Cell term, bool at_end, bool from_consult, ConsultState* consult) {
  const WellKnownAtoms& A = Atoms();
  auto refuse = [&](ClauseError::Kind kind, Cell culprit, Predicate* pred) {
    ClauseError e;
    e.kind = kind;
    e.culprit = culprit;
    e.pred = pred;
    if (consult != nullptr) {
      e.line = consult->line;
      e.column = consult->column;
    }
    return e;
  };
  term = Deref(s, term);
  // One flat predicate space: a module qualifier (user:Head, M:(H :- B)) names
  // where SWI-Prolog would put the clause, and is dropped.
  const AtomId colon = Intern(":");
  auto unqualify = [&](Cell c) {
    while (c.tag == kStr && AtomOf(s[c.value]) == colon && s[c.value].aux == 2 &&
           Deref(s, s[c.value + 1]).tag == kAtom)
      c = Deref(s, s[c.value + 2]);
    return c;
  };
  term = unqualify(term);
  Cell head = term;
  Cell body = MakeAtomCell(A.true_);
  if (term.tag == kStr && AtomOf(s[term.value]) == Intern(":-") && s[term.value].aux == 2) {
    head = unqualify(Deref(s, s[term.value + 1]));
    body = Deref(s, s[term.value + 2]);
  }
  if (head.tag == kRef) return refuse(ClauseError::Kind::kInstantiation, head, nullptr);
  if (head.tag != kAtom && head.tag != kStr)
    return refuse(ClauseError::Kind::kNotCallable, head, nullptr);
  if (body.tag == kInt || body.tag == kFloat || body.tag == kString)
    return refuse(ClauseError::Kind::kNotCallable, body, nullptr);

  std::unique_ptr<Clause> clause = CopyClause(s, head, body);
  if (clause == nullptr) return refuse(ClauseError::Kind::kCyclic, term, nullptr);
  // The clause outlives the query that asserted it: so do its atoms.
  PinCells(clause->cells.data(), clause->cells.size());
  CompileHead(*clause);

  AtomId name = head.tag == kAtom ? AtomOf(head) : AtomOf(s[head.value]);
  uint32_t arity = head.tag == kAtom ? 0 : s[head.value].aux;
  Predicate* p = Lookup(name, arity);
  if (from_consult && consult != nullptr && p->foreign.load() && !p->system.load() &&
      p->control.load() == 0) {
    // A consulted definition of an embedder's native (KnowRob's owl_has/3 in
    // owl.pl) takes its place. det/nondet stay set: a running call may still
    // hold them; `foreign` alone decides how a new call runs.
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (p->foreign.exchange(false)) consult->replaced_foreign.push_back(p);
  }
  if (p->foreign.load() || p->control.load() != 0) {
    return refuse(ClauseError::Kind::kStaticProcedure, head, p);
  }
  clause->pred = p;
  const std::vector<Cell>& cells = clause->cells;
  for (int i = 0; i < kMaxIndexedArgs; ++i) {
    clause->keys[i] = static_cast<uint32_t>(i) < arity
                          ? TemplateKey(cells, cells[clause->head.value + 1 + i])
                          : ArgKey{};
  }

  if (!CompileBody(*clause)) return refuse(ClauseError::Kind::kNotCallable, body, nullptr);
  InstallClause(p, clause.release(), at_end, from_consult, consult);
  return ClauseError{};
}

void Program::Retire(ClauseArray* arr, std::vector<Clause*> clauses) {
  uint64_t gen = generation_.fetch_add(1) + 1;
  std::lock_guard<std::mutex> lock(retire_mu_);
  retired_.push_back(Retired{gen, arr, std::move(clauses)});
  ReclaimLocked();
}

void Program::ReclaimLocked() {
  uint64_t min_active = active_queries_.empty() ? UINT64_MAX : *active_queries_.begin();
  auto keep = std::partition(retired_.begin(), retired_.end(),
                             [&](const Retired& r) { return r.gen > min_active; });
  for (auto it = keep; it != retired_.end(); ++it) {
    for (Clause* c : it->clauses) delete c;
    delete it->arr;
  }
  retired_.erase(keep, retired_.end());
}

uint64_t Program::RegisterQuery() {
  std::lock_guard<std::mutex> lock(retire_mu_);
  uint64_t gen = generation_.load();
  active_queries_.insert(gen);
  return gen;
}

void Program::UnregisterQuery(uint64_t gen) {
  std::lock_guard<std::mutex> lock(retire_mu_);
  auto it = active_queries_.find(gen);
  if (it != active_queries_.end()) active_queries_.erase(it);
  if (!retired_.empty()) ReclaimLocked();
}

void Program::Erase(Clause* c) {
  std::lock_guard<std::mutex> lock(db_mutex_);
  if (c->erased_at.load() != UINT64_MAX) return;
  c->erased_at.store(generation_.fetch_add(1) + 1, std::memory_order_release);
  ClauseArray* arr = c->pred->clauses.load();
  if (arr != nullptr) {
    arr->live--;
    uint32_t size = arr->size.load();
    if (size > 16 && arr->live < size / 2) Compact(c->pred);
  }
}

void Program::EraseAll(Predicate* p) {
  // Caller may or may not hold db_mutex_: take it only via the public path.
  ClauseArray* arr = p->clauses.load();
  if (arr == nullptr) return;
  uint32_t size = arr->size.load();
  uint64_t gen = generation_.fetch_add(1) + 1;
  for (uint32_t i = 0; i < size; ++i) {
    uint64_t expected = UINT64_MAX;
    arr->slots[i]->erased_at.compare_exchange_strong(expected, gen);
  }
  arr->live = 0;
  Compact(p);
}

void Program::Compact(Predicate* p) {
  ClauseArray* arr = p->clauses.load();
  uint32_t size = arr->size.load();
  auto* fresh = new ClauseArray(std::max<uint32_t>(4, arr->live * 2));
  uint32_t n = 0;
  std::vector<Clause*> erased;
  for (uint32_t i = 0; i < size; ++i) {
    Clause* c = arr->slots[i];
    if (c->erased_at.load() == UINT64_MAX) {
      fresh->slots[n++] = c;
    } else {
      erased.push_back(c);
    }
  }
  fresh->live = n;
  fresh->size.store(n, std::memory_order_release);
  p->clauses.store(fresh, std::memory_order_release);
  Retire(arr, std::move(erased));
}

const uint32_t* ArgIndex::Find(const ArgKey& key, uint32_t* n) const {
  const size_t mask = table.size() - 1;
  for (size_t h = ArgKeyHash()(key) & mask;; h = (h + 1) & mask) {  // never full: terminates
    const Slot& s = table[h];
    if (s.key.tag == 0) {
      // Never nullptr (an empty vector's data() may be): the solver reads
      // nullptr as "no index" and would scan every clause.
      static const uint32_t kNoPositions = 0;
      *n = static_cast<uint32_t>(var_only.size());
      return var_only.empty() ? &kNoPositions : var_only.data();
    }
    if (s.key == key) {
      *n = s.count;
      return s.count == 1 ? &s.begin : positions.data() + s.begin;
    }
  }
}

const ArgIndex* Program::GetIndex(ClauseArray* arr, int arg) {
  ArgIndex* idx = arr->index[arg].load(std::memory_order_acquire);
  uint32_t size = arr->size.load(std::memory_order_acquire);
  if (idx != nullptr && size - idx->covered <= idx->covered / 2 + 8) return idx;
  std::lock_guard<std::mutex> lock(db_mutex_);
  idx = arr->index[arg].load(std::memory_order_acquire);
  size = arr->size.load(std::memory_order_acquire);
  if (idx != nullptr && size - idx->covered <= idx->covered / 2 + 8) return idx;
  auto* fresh = new ArgIndex();
  fresh->covered = size;
  // Pass 1: count the clauses of each key (and the variable-key ones).
  uint32_t nvar = 0;
  for (uint32_t i = 0; i < size; ++i) nvar += arr->slots[i]->keys[arg].tag == 0 ? 1 : 0;
  size_t cap = 16;
  while (cap * 2 < (size - nvar) * size_t{3})
    cap *= 2;  // <= 2/3 full even if every key is distinct
  fresh->table.resize(cap);
  const size_t mask = cap - 1;
  ArgKeyHash hash;
  std::vector<uint32_t> slot_of(size, UINT32_MAX);
  std::vector<uint32_t> used;  // occupied slots, in first-seen order
  for (uint32_t i = 0; i < size; ++i) {
    const ArgKey& k = arr->slots[i]->keys[arg];
    if (k.tag == 0) continue;
    size_t h = hash(k) & mask;
    while (fresh->table[h].key.tag != 0 && !(fresh->table[h].key == k)) h = (h + 1) & mask;
    ArgIndex::Slot& s = fresh->table[h];
    if (s.key.tag == 0) {
      s.key = k;
      used.push_back(static_cast<uint32_t>(h));
    }
    ++s.count;
    slot_of[i] = static_cast<uint32_t>(h);
  }
  // Each key's list also holds the variable-key clauses. A list of exactly
  // one candidate lives in the slot itself (count == 1 means inline).
  constexpr uint32_t kInline = UINT32_MAX;
  uint32_t offset = 0;
  for (uint32_t h : used) {
    ArgIndex::Slot& s = fresh->table[h];
    s.count += nvar;
    if (s.count == 1) {
      s.begin = kInline;
    } else {
      s.begin = offset;
      offset += s.count;
    }
    s.count = 0;  // refilled below
  }
  fresh->positions.resize(offset);
  // Pass 2: fill in clause order. A variable key goes into every key's list.
  for (uint32_t i = 0; i < size; ++i) {
    if (slot_of[i] == UINT32_MAX) {
      fresh->var_only.push_back(i);
      for (uint32_t h : used) {
        ArgIndex::Slot& s = fresh->table[h];
        fresh->positions[s.begin + s.count++] = i;
      }
    } else {
      ArgIndex::Slot& s = fresh->table[slot_of[i]];
      if (s.begin == kInline) {
        s.begin = i;
        s.count = 1;
      } else {
        fresh->positions[s.begin + s.count++] = i;
      }
    }
  }
  if (idx != nullptr) arr->old_indexes.push_back(idx);
  arr->index[arg].store(fresh, std::memory_order_release);
  return fresh;
}

}  // namespace somkb::engine::internal
