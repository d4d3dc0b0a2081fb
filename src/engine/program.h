// SPDX-License-Identifier: BSD-3-Clause
//
// The program an Engine shares between its queries: predicates with their
// compiled clauses and indexes, foreign predicates, operators, flags and
// global variables.
//
// Thread safety
// -------------
// Readers (running queries) take no lock to select clauses: a predicate's
// clauses live in an immutable-prefix ClauseArray published through an
// atomic pointer; assertz appends into reserved capacity past every reader's
// snapshot, other changes publish a new array. Writers (assert, retract,
// consult, index building) hold Program::db_mutex_. Replaced arrays and
// erased clauses are retired and freed only when no query that started
// before the change is still alive (generation counting).
//
// Logical update view: a call snapshots the array and its size (additions
// invisible) and the generation (clauses erased later stay visible to it).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/cells.h"
#include "engine/ops.h"
#include "engine/reader.h"
#include "somkb/engine/builtin.h"
#include "somkb/engine/engine.h"

namespace somkb::engine::internal {

struct Predicate;

// Index key of one argument: what first-argument (or k-th) indexing compares.
struct ArgKey {
  uint8_t tag =
      0;  // 0: variable / not indexable (matches anything); else kAtom/kInt/kFloat/kFunctor
  uint32_t aux = 0;
  uint64_t value = 0;
  bool operator==(const ArgKey& o) const {
    return tag == o.tag && aux == o.aux && value == o.value;
  }
};
struct ArgKeyHash {
  size_t operator()(const ArgKey& k) const {
    // splitmix64 finaliser: consecutive integers spread over the whole table.
    uint64_t x = k.value ^ (uint64_t{k.aux} << 40) ^ (uint64_t{k.tag} << 56);
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return static_cast<size_t>(x ^ (x >> 31));
  }
};

constexpr int kMaxIndexedArgs = 4;

// What a compiled body goal does.
enum class GoalKind : uint8_t {
  kCall,  // call `pred` with the arguments of `term`
  kCut,   // cut to the clause's barrier
  kVar,   // the goal is a variable: call/1 of its value
  kTrue,
};

struct BodyGoal {
  GoalKind kind = GoalKind::kCall;
  Predicate* pred = nullptr;
  Cell term;  // the goal in Clause::cells (kAtom, kStr or kVarSlot)
};

// One step of a compiled clause head (Clause::head_ops), run by
// Machine::TryClause against the call's arguments in order. kH* ops take the
// next argument; kHStr(f) is followed by one kU* op per argument of f, which
// take the arguments of the caller's term (read mode) or fill the new term
// (write mode, the caller's argument being unbound). First occurrences store
// without looking at the slot, so their slots need no initialisation; kHInit
// marks a slot whose first occurrence is inside a nested term, which the
// generic UnifyHead/Build handle (they expect an unset slot).
enum HeadOpKind : uint8_t {
  kHInit,    // x: slot to set to kUnset before the others run
  kHFirst,   // x: slot; first occurrence
  kHSlot,    // x: slot; later occurrence
  kHAtomic,  // x: index in cells of an atomic cell
  kHTmpl,    // x: index in cells of a string or nested term (generic unification)
  kHStr,     // x: index in cells of a functor cell; its arguments' kU* ops follow
  kUFirst,
  kUSlot,
  kUAtomic,
  kUTmpl,
};
struct HeadOp {
  HeadOpKind kind;
  uint32_t x;
};

// How TryClause unifies a clause head.
enum class HeadMode : uint8_t {
  kGeneric,  // UnifyHead per argument (every slot starts unset)
  kSimple,   // each argument is atomic or a variable's first occurrence
  kOps,      // head_ops
};

// A compiled clause: the term with variables numbered 0..num_vars-1
// (kVarSlot cells); kStr/kString values index into `cells`. The head's
// variables are numbered first: slots [0, head_vars).
struct Clause {
  std::vector<Cell> cells;
  Cell head;
  std::vector<BodyGoal> body;
  std::unique_ptr<HeadOp[]> head_ops;  // kOps only (a bare array: facts are most clauses)
  uint32_t num_vars = 0;
  uint32_t head_vars = 0;
  uint32_t num_head_ops = 0;
  HeadMode head_mode = HeadMode::kGeneric;
  ArgKey keys[kMaxIndexedArgs];
  Predicate* pred = nullptr;
  std::atomic<uint64_t> erased_at{UINT64_MAX};  // generation of the retract; MAX: live
  Cell body_term;  // the whole body (for clause/2, listing), in `cells`
  bool visible(uint64_t gen) const { return erased_at.load(std::memory_order_acquire) > gen; }
};

// Candidate clause positions for each key of one argument: a flat
// open-addressing table (one probe, no per-key allocation, ~28 bytes per
// key) over one array of positions. A key's list holds, in clause order, the
// clauses with that key and those whose argument is a variable; a key with a
// single candidate keeps it in its slot. Immutable once published.
struct ArgIndex {
  struct Slot {
    ArgKey key;          // tag 0: empty slot
    uint32_t begin = 0;  // offset in `positions`, or the position itself when count == 1
    uint32_t count = 0;
  };
  uint32_t covered = 0;     // positions [0, covered) of the array are indexed
  std::vector<Slot> table;  // size is a power of two, at most 2/3 full
  std::vector<uint32_t> positions;
  std::vector<uint32_t> var_only;  // clauses whose key is a variable (for keys not in the table)
  // The candidate positions for `key` (clause order; never nullptr, even when
  // there are none); *n is their number.
  const uint32_t* Find(const ArgKey& key, uint32_t* n) const;
  // Memory held, for statistics.
  size_t Bytes() const {
    return table.capacity() * sizeof(Slot) +
           (positions.capacity() + var_only.capacity()) * sizeof(uint32_t);
  }
};

// The clauses of a predicate, in order. Slots [0, size) are immutable.
struct ClauseArray {
  explicit ClauseArray(uint32_t cap) : capacity(cap), slots(new Clause*[cap]) {}
  ~ClauseArray() {
    for (auto& idx : index) delete idx.load();
    for (ArgIndex* idx : old_indexes) delete idx;
  }
  uint32_t capacity;
  std::unique_ptr<Clause*[]> slots;
  std::atomic<uint32_t> size{0};
  std::atomic<ArgIndex*> index[kMaxIndexedArgs] = {};
  std::vector<ArgIndex*> old_indexes;  // replaced indexes, freed with the array
  uint32_t live = 0;                   // writer-side count of visible clauses
};

struct Predicate {
  AtomId name = 0;
  uint32_t arity = 0;
  std::atomic<ClauseArray*> clauses{nullptr};
  std::atomic<bool> dynamic{false};
  std::atomic<bool> defined{false};  // has had clauses or a declaration
  bool discontiguous = false;
  bool multifile = false;
  std::atomic<bool> tabled{false};
  std::atomic<bool> library{false};  // defined by the bundled library (user may redefine)
  std::atomic<int> control{0};       // ControlId for control constructs and core builtins
  DetFn det;                         // foreign deterministic
  NondetFn nondet;                   // foreign nondeterministic
  std::atomic<bool> foreign{false};
  // An engine builtin (core, library, consult...): never replaced by consulted
  // clauses. A foreign predicate an embedder registers later (KnowRob-named
  // ones such as owl_has/3) is not, and a consulted definition replaces it,
  // so KnowRob's own modules load unmodified.
  std::atomic<bool> system{false};
  // The core is/2 (1) or arithmetic comparison (2 + op: =:= =\= < > =< >=):
  // the solver evaluates such body goals from the clause template. Set once
  // when the core builtins are installed; 0 again if the embedder replaces it.
  std::atomic<uint8_t> arith{0};
  std::string defining_file;  // consult that defined it (reconsult wipes)
};

// Why Program::AddClause refused a clause: the ISO error that assert/1
// raises for it, and what ConsultText reports.
struct ClauseError {
  enum class Kind : uint8_t {
    kNone,             // the clause was added
    kInstantiation,    // instantiation_error: the head is a variable
    kNotCallable,      // type_error(callable, Culprit): head or a body goal is not callable
    kStaticProcedure,  // permission_error(modify, static_procedure, Name/Arity)
    kCyclic,           // representation_error(cyclic_term): a clause is a finite term
  };
  Kind kind = Kind::kNone;
  Cell culprit;  // kNotCallable: the head or body goal, in the store given to AddClause
  Predicate* pred = nullptr;  // kStaticProcedure: the builtin or control construct
  int line = 0;               // the clause's position in a consulted text; 0: not from a text
  int column = 0;
  bool ok() const { return kind == Kind::kNone; }
};

// Kinds of trouble while consulting one text.
struct ConsultState {
  std::string file;
  std::vector<Diagnostic>* diagnostics;
  int line = 0;  // position of the clause being added (ClauseError::line)
  int column = 0;
  bool had_error = false;
  std::vector<std::string> initialization_goals;  // text, run after load
  std::vector<std::pair<int, int>> initialization_pos;
  std::unordered_map<Predicate*, bool> seen;  // predicates defined in this text
  Predicate* last_pred = nullptr;
  std::vector<Predicate*> replaced_foreign;  // natives this text redefined (for a warning)
  // The text is a module (module/2): its definition of a static predicate
  // that another file defined replaces that one, as SWI-Prolog's module-local
  // definition would hide it (KnowRob's rdf_triple/3 over somkb's kb/rdf.pl).
  bool module_file = false;
  std::vector<Predicate*> replaced_static;
};

class Program {
 public:
  Program();
  ~Program();

  // Finds or creates the predicate name/arity (stable pointer).
  Predicate* Lookup(AtomId name, uint32_t arity);
  // Finds without creating; nullptr if unknown.
  Predicate* Find(AtomId name, uint32_t arity) const;
  std::vector<Predicate*> AllPredicates() const;

  // Compiles `term` (a clause Head or Head :- Body in `s`) and adds it.
  // On refusal nothing is added and the error says why (culprit in `s`).
  ClauseError AddClause(
      const Store& s, Cell term, bool at_end, bool from_consult, ConsultState* consult = nullptr);
  // Marks a clause erased (retract). Caller holds no lock.
  void Erase(Clause* c);
  // Erases all clauses of p (abolish, retractall(_), reconsult).
  void EraseAll(Predicate* p);

  // Returns the index of argument `arg` of the array, building it if absent
  // or stale (caller decides it is worth it). Never null.
  const ArgIndex* GetIndex(ClauseArray* arr, int arg);

  uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

  // Queries register so that retired memory outlives them.
  uint64_t RegisterQuery();
  void UnregisterQuery(uint64_t gen);

  OpTable& ops() { return ops_; }
  const OpTable& ops() const { return ops_; }

  // Flags.
  std::atomic<DoubleQuotes> double_quotes{DoubleQuotes::kString};
  std::atomic<bool> occurs_check{false};
  std::atomic<int> unknown_error{1};  // 1: error, 0: fail
  std::mutex flag_mu;
  std::map<AtomId, OwnedTerm> user_flags;  // flags created by set_prolog_flag/create_prolog_flag

  // Global variables (nb_setval): name -> copy.
  std::mutex globals_mu;
  std::unordered_map<AtomId, OwnedTerm> globals;

  std::mutex& db_mutex() { return db_mutex_; }

  // Source files consulted, for reconsult.
  std::map<std::string, std::vector<Predicate*>> file_preds;
  // Files loaded by use_module/ensure_loaded (absolute paths): loaded once.
  std::mutex loaded_mu;
  std::set<std::string> loaded_once;

 private:
  void Retire(ClauseArray* arr, std::vector<Clause*> clauses);
  void ReclaimLocked();
  void Compact(Predicate* p);
  // The parts of AddClause after the clause's cells are copied.
  bool CompileBody(Clause& clause);
  void InstallClause(
      Predicate* p, Clause* c, bool at_end, bool from_consult, ConsultState* consult);

  mutable std::shared_mutex preds_mu_;
  std::unordered_map<uint64_t, std::unique_ptr<Predicate>> preds_;
  std::mutex db_mutex_;
  std::atomic<uint64_t> generation_{1};
  OpTable ops_;

  struct Retired {
    uint64_t gen;
    ClauseArray* arr;
    std::vector<Clause*> clauses;
  };
  std::mutex retire_mu_;
  std::vector<Retired> retired_;
  std::multiset<uint64_t> active_queries_;
};

// The index key of cell c (already dereferenced) whose compound terms point
// into `cells` (a query's heap or a clause's cells).
template <typename Cells>
ArgKey KeyOfCell(const Cells& cells, Cell c) {
  switch (c.tag) {
    case kAtom:
      return ArgKey{kAtom, 0, c.value};
    case kInt:
      return ArgKey{kInt, 0, c.value};
    case kFloat:
      return ArgKey{kFloat, 0, c.value};
    case kStr:
      return ArgKey{kFunctor, cells[c.value].aux, cells[c.value].value};
    default:
      return ArgKey{};
  }
}

// Computes the index key of a term (deref'd) in store s. Inline: every call
// of a predicate computes one or more.
inline ArgKey KeyOf(const Store& s, Cell c) { return KeyOfCell(s, Deref(s, c)); }

}  // namespace somkb::engine::internal
