// SPDX-License-Identifier: BSD-3-Clause
//
// The Machine runs one query: a heap of cells, a trail, a choicepoint stack
// and a continuation (a chain of frames that live in the heap). Resolution
// is an explicit loop: no C++ recursion grows with the Prolog depth.
//
// Invariants
// ----------
// (1) The continuation is `pend_clause_` (a one-goal body entered last, if
//     any) followed by `cont_`, a chain of 6-cell frame blocks in the heap;
//     a frame newer than the newest choicepoint (index >= its heap_top) is
//     referenced by nobody else and may be updated in place (this is what
//     makes last-call optimisation and GC give constant memory for loops).
// (2) Backtracking to choicepoint C truncates the heap to C.heap_top and
//     undoes trail entries [C.trail_top, end). A binding is trailed only if
//     the bound cell is older than the newest choicepoint.
// (3) Garbage collection runs only between goals, when the live roots are
//     exactly: cont_, the choicepoints, the trail, query variables and
//     backtrackable globals. It slides live cells down keeping their order,
//     so choicepoint heap marks stay meaningful.
#pragma once

#include <any>
#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "engine/cells.h"
#include "engine/program.h"
#include "somkb/engine/builtin.h"
#include "somkb/engine/engine.h"

namespace somkb::engine::internal {

constexpr uint64_t kNone = ~uint64_t{0};

// Control constructs and solver-level builtins (Predicate::control).
enum Control : int {
  kCtlNone = 0,
  kCtlConj,
  kCtlDisj,
  kCtlIfThen,
  kCtlSoftIf,
  kCtlNot,
  kCtlCall,  // call/1..8
  kCtlCatch,
  kCtlFindall,   // findall/3
  kCtlFindall4,  // findall/4
  kCtlForall,
  kCtlCutTo,      // '$cut'(K)
  kCtlSoftCut,    // '$softcut'(K)
  kCtlCatchExit,  // '$catch_exit'(K)
  kCtlCollect,    // '$fa_collect'(Id, T)
  kCtlTableAdd,   // '$tbl_add'(Id, Goal)
  kCtlTableRun,   // '$tbl_run'(Goal): clauses of a tabled goal, bypassing the table
  kCtlTrue,
  kCtlFail,
  kCtlNotUnify,
  kCtlUnify,
  kCtlCut,  // !/0 called through call/1 or as a term
  kCtlApply,
  kCtlOutputPop,  // '$output_pop'(Sink)
  kCtlWithOutput,
  kCtlOnce,
  kCtlIgnore,
  kCtlCallCleanup,
  kCtlCleanupRun,
};

struct TrailEntry {
  uint64_t index;
  Cell old;
};

enum class CpKind : uint8_t {
  kClauses,  // more clauses of a predicate
  kGoal,     // an alternative goal (disjunction, if-then-else)
  kForeign,  // a nondeterministic foreign predicate
  kCatch,    // catch/3 frame
  kCatchReactivate,
  kFindall,       // end of a findall: build the list
  kDead,          // removed by soft-cut; skipped
  kTableIter,     // end of one fixpoint iteration of a tabled call
  kTableAnswers,  // returning answers of a completed table
  kBarrier,       // bottom of a nested run (never retried)
};

// Iterates the candidate clauses of one call (logical update view).
struct ClauseIter {
  ClauseArray* arr = nullptr;
  uint32_t size = 0;               // snapshot of arr->size at the call
  uint64_t gen = 0;                // generation at the call
  const uint32_t* list = nullptr;  // index candidates, or nullptr
  uint32_t list_size = 0;
  uint32_t pos = 0;         // next position in list, or in the array
  uint32_t tail_start = 0;  // where the unindexed tail starts (after list)
  uint8_t nkeys = 0;
  ArgKey keys[kMaxIndexedArgs];
};

struct ChoicePoint {
  CpKind kind;
  bool active = true;  // kCatch: false after its goal exited
  uint64_t heap_top;
  uint64_t trail_top;
  uint64_t cont;          // continuation to resume
  uint64_t cut_b = 0;     // kGoal: cut barrier of the alternative
  Cell goal;              // kGoal: the alternative
  uint64_t args = kNone;  // heap index of a saved-argument block (kFrame header)
  uint32_t nargs = 0;
  // kClauses
  Predicate* pred = nullptr;
  ClauseIter it;
  Clause* pending = nullptr;  // the next candidate (already found)
  uint32_t pos = 0;           // kTableAnswers: next answer
  uint64_t gen = 0;           // kTableIter: answer count when the iteration began
  // kForeign
  std::unique_ptr<std::any> state;
  // kFindall / kTableIter / kTableAnswers / kCatchReactivate
  uint64_t aux = 0;
};

// A findall/3 collector: solutions copied out of the heap.
struct Collector {
  Store store;
  std::vector<Cell> roots;
};

// Thrown (as a C++ exception) to raise a Prolog exception; the ball is in
// Machine::ball_.
struct PrologThrow {};

// One tabled call variant: its answers (self-contained copies) and state.
struct Table {
  enum State { kEvaluating, kIncomplete, kComplete } state = kEvaluating;
  Store store;
  std::vector<Cell> answers;
  // The answers' variant keys, for the duplicate check: one arena and an
  // open-addressing index, so that dropping a table of a million answers
  // is a few frees (a node per key made freeing a query stopped by its
  // time limit take 100-150 ms past the limit).
  std::string key_arena;
  std::vector<size_t> key_ends;  // key k is key_arena[key_ends[k-1], key_ends[k])
  std::vector<uint32_t> slots;   // 0: empty; else key index + 1
  // Adds the variant key unless present; true if it was new.
  bool InsertKey(std::string_view variant);
  std::string key;  // its variant key in table_index_
  bool depends_on_older = false;
  size_t leader_depth = 0;
};

class Machine {
 public:
  Machine(Program* program, Engine* engine, QueryOptions options);
  ~Machine();

  enum class RunResult { kTrue, kFalse, kError };

  // Sets the goal (a term on the heap). Run() then gives the first solution,
  // later calls the next ones.
  void SetGoal(Cell goal);
  RunResult Run();
  // Discards the remaining alternatives.
  void Close();

  // --- used by builtins ---
  Store& heap() { return heap_; }
  const Store& heap() const { return heap_; }
  Program* program() { return program_; }
  Engine* engine() { return engine_; }
  const QueryOptions& options() const { return options_; }
  uint64_t inferences() const { return inferences_; }
  std::chrono::steady_clock::time_point start_time() const { return start_; }

  Cell NewVar() {
    uint64_t i = heap_.size();
    heap_.push_back(MakeRef(i));
    return MakeRef(i);
  }
  Cell NewCompound(AtomId name, std::initializer_list<Cell> args) {
    uint64_t base = heap_.size();
    heap_.push_back(MakeFunctorCell(name, static_cast<uint32_t>(args.size())));
    for (const Cell& a : args) heap_.push_back(a);
    return MakeStrCell(base);
  }
  Cell NewCompound(AtomId name, const std::vector<Cell>& args) {
    uint64_t base = heap_.size();
    heap_.push_back(MakeFunctorCell(name, static_cast<uint32_t>(args.size())));
    for (const Cell& a : args) heap_.push_back(a);
    return MakeStrCell(base);
  }
  Cell NewList(const std::vector<Cell>& items, Cell tail);
  Cell NewList(std::span<const TermRef> items, Cell tail);
  // Builds template t of clause c on the heap (variables in the environment at env).
  Cell BuildTemplate(const Clause& c, Cell t, uint64_t env) { return Build(c, t, env); }
  Cell Deref(Cell c) const { return internal::Deref(heap_, c); }

  // Unifies a and b (rational trees: terminates on cyclic terms). The occurs
  // check is on if the program's flag is, or inside UnifyWithOccursCheck.
  bool Unify(Cell a, Cell b);
  // unify_with_occurs_check/2: the check is on for this call of this query only.
  bool UnifyWithOccursCheck(Cell a, Cell b);
  // Raises resource_error(time/cancelled/memory) if the query is past its
  // deadline, cancelled or over its memory budget; for loops inside builtins.
  void PollLimits();
  // The cancel flag and the deadline only (around a collection, which judges memory itself).
  void PollDeadline();
  // What counts against the memory budget: heap, trail, choicepoints,
  // findall and table stores, output captures, and what the query added to
  // the shared program (clauses asserted, atoms made).
  size_t UsedBytes() const;
  // resource_error(memory) if `bytes` more would pass the budget.
  void Charge(size_t bytes);
  // Clauses this query added to the program (assert): counted until it ends.
  void AddProgramBytes(size_t bytes) { program_bytes_ += bytes; }
  // Binds the unbound variable at heap index v to value (trailed if needed).
  void Bind(uint64_t v, Cell value) {
    if (!cps_.empty() && v < cps_.back().heap_top) trail_.push_back({v, heap_[v]});
    heap_[v] = value;
  }
  // Destructive assignment that backtracking undoes (setarg/3, b_setval).
  void TrailedAssign(uint64_t index, Cell value) {
    trail_.push_back({index, heap_[index]});
    heap_[index] = value;
  }
  int Compare(Cell a, Cell b) const;
  // Copies clause c into the heap with fresh variables.
  void RenameClause(const Clause& c, Cell* head, Cell* body);
  // True if `head` unifies with the head of c (leaves no bindings).
  bool Matches(Cell head, const Clause& c);

  [[noreturn]] void ThrowBall(Cell ball);
  [[noreturn]] void ThrowError(Cell formal, Cell context);
  [[noreturn]] void ThrowResource(AtomId what);
  // error(Formal, context(Name/Arity, _)) for the predicate being called.
  Cell ContextTerm();
  Cell ball() const { return ball_root_; }
  const Store& ball_store() const { return ball_store_; }

  // Output.
  void Write(std::string_view text);
  // Write, bypassing set_output/1: user_output named explicitly.
  void WriteUser(std::string_view text);
  // The streams this query opened (library/streams.cc): closed when it ends.
  std::shared_ptr<void>& stream_table() { return stream_table_; }
  // set/clear set_output/1's target (a stream other than user_output).
  void set_output_redirect(std::function<void(std::string_view)> f) { redirect_ = std::move(f); }
  std::vector<std::string>& captures() { return captures_; }
  AtomScope& atom_scope() { return atom_scope_; }
  void Flush();

  // Reads and writes with this engine's operators and flags.
  std::string TermText(Cell t, const WriteOptions& o) const;
  ReadOptions read_options() const;

  // Backtrackable globals (b_setval).
  std::unordered_map<AtomId, uint64_t>& bglobals() { return bglobals_; }
  // nb_setval globals of an isolated query (QueryOptions::isolated).
  std::unordered_map<AtomId, OwnedTerm>& local_globals() { return local_globals_; }

  // The predicate being called (for error contexts).
  Predicate* current_pred() const { return current_pred_; }
  std::vector<Cell>& args() { return args_; }

  // Query variables: heap indices of the goal's variables.
  std::vector<uint64_t>& query_vars() { return query_vars_; }

  // Calls `goal` in this query as call/1 would, from inside a builtin: it is
  // pushed as the next goal to run after the builtin returns true.
  void PushGoal(Cell goal, uint64_t cut_barrier);
  uint64_t CpHeight() const { return cps_.size(); }
  // The clause activations that still have goals to run, innermost first,
  // as (clause, environment) pairs (prolog_current_frame/1). A clause whose
  // last goal is running has no frame left (last-call optimisation).
  std::vector<std::pair<const Clause*, uint64_t>> ClauseFrames() const;
  void SetHalt(int code) { halt_code_ = code; }
  int halt_code() const { return halt_code_; }
  bool halted() const { return halt_code_ >= 0; }

  // Test hooks.
  size_t TEST_HeapSize() const { return heap_.size(); }
  size_t TEST_ChoicePoints() const { return cps_.size(); }
  uint64_t TEST_GcRuns() const { return gc_runs_; }

 private:
  friend class CallContext;
  template <typename CellAt>
  Cell NewListOf(size_t n, CellAt cell, Cell tail);
  bool Step();
  // Runs body goal g of clause c (environment env, cut barrier cut_b); the
  // continuation is already set to what follows it.
  bool RunBodyGoal(const Clause* c, const BodyGoal& g, uint64_t env, uint64_t cut_b);
  bool Backtrack();
  bool HandleThrow();
  // Raises error(Formal(What), _) from the solver loop; false if uncaught.
  bool RaiseInternal(AtomId formal, AtomId what);
  bool SolveGoalTerm(Cell goal, uint64_t cut_b);
  // program_->Find through a small cache: a goal called as a term (call/N,
  // the library's meta-predicates) would take the program's lock every time.
  Predicate* FindPred(AtomId name, uint32_t arity);
  bool CallPred(Predicate* p, uint32_t n, uint64_t cut_b);
  // is/2 or an arithmetic comparison written in a clause body, evaluated
  // from the template (no heap term for the expression).
  bool CallArith(const Clause& c, const BodyGoal& g, uint64_t env, int op);
  bool CallControl(int ctl, uint32_t n, uint64_t cut_b);
  // The control families CallControl dispatches to (args_ hold the arguments).
  bool NotUnifiable();                       // \=/2
  bool CallBranch(int ctl, uint64_t cut_b);  // , ; -> *-> \+ once ignore forall
  bool CallMeta(uint32_t n);                 // call/1..8
  void RunMarker(int ctl);                   // '$cut', '$softcut', '$catch_exit'
  bool CallCatch(uint64_t cut_b);            // catch/3
  bool CallFindall(uint32_t n);              // findall/3,4
  bool CollectSolution();                    // '$fa_collect': copy one solution, fail
  bool AddTableAnswer();                     // '$tbl_add': record a new answer, fail
  // Backtracking into the choicepoint kinds that end a findall or a table
  // iteration, or return a table's next answer; false: backtrack further.
  bool FinishFindall(ChoicePoint& cp);
  bool NextTableIteration(ChoicePoint& cp);
  bool NextTableAnswer(ChoicePoint& cp);
  bool CallForeign(Predicate* p, uint32_t n);
  bool RetryForeign(ChoicePoint& cp);
  bool ResolveClauses(Predicate* p, uint32_t n);
  // ResolveClauses for a predicate of at most 8 clauses (no index).
  bool ResolveFew(Predicate* p, ClauseArray* arr, uint32_t size, uint32_t n);
  bool TryClause(Clause* c, uint64_t cut_b, uint32_t n);
  bool UnifyHead(const Clause& c, Cell t, Cell v, uint64_t env);
  // Runs c.head_ops against args_ (see HeadOpKind).
  bool RunHeadOps(const Clause& c, uint64_t env);
  // Unifies clause variable `slot` with v; an unset slot just takes v.
  bool UnifySlot(uint64_t env, uint32_t slot, Cell v);
  Cell Build(const Clause& c, Cell t, uint64_t env);
  // The value of clause variable `slot` in frame `env`; its first use makes
  // the slot a fresh variable.
  Cell SlotValue(uint64_t env, uint64_t slot) {
    const uint64_t idx = env + 1 + slot;
    if (heap_[idx].tag == kUnset) heap_[idx] = MakeRef(idx);
    return heap_[idx];
  }
  Clause* NextCandidate(ClauseIter& it);
  void LoadArgs(const Clause& c, Cell goal_term, uint64_t env, uint32_t n);
  uint64_t PushFrame(
      uint64_t kind, Cell a, uint64_t pc, uint64_t env, uint64_t next, uint64_t cut_b);
  uint64_t SaveArgs(uint32_t n);
  void RestoreArgs(uint64_t block, uint32_t n);
  void UndoTrail(uint64_t mark);
  void CutTo(uint64_t height);
  void PopCp();
  bool IfThenElse(Cell c, Cell t, Cell e, uint64_t cut_b, bool soft);
  bool TableRun(Cell goal);
  uint64_t ProtectedTop() const { return cps_.empty() ? 0 : cps_.back().heap_top; }
  ChoicePoint& PushCp(CpKind kind);
  void CheckLimits();
  void CheckMemory();
  void Collect();
  bool Occurs(uint64_t var, Cell t) const;
  // Unify's memo of compound pairs (a, b) entered, used past its threshold;
  // n counts such pairs in this call (1: the first, which clears the memo).
  bool EnterPair(uint64_t a, uint64_t b, uint64_t n);
  bool TabledCall(Predicate* p, uint32_t n);
  bool ConsumeTable(size_t table_id, uint64_t goal_block, uint32_t start);
  Cell TextTermToHeap(std::string_view text);
  [[noreturn]] void ThrowUnknown(Predicate* p);
  // An unknown procedure: raise, warn and fail, or fail (flag unknown).
  bool Unknown(Predicate* p);
  // ISO body check before call/1 & co: type_error(callable, G) if any
  // conjunct/disjunct of G is a number or string.
  void CheckBody(Cell goal);
  Cell CallGoalFromArgs(uint32_t n, uint32_t extra);

  // Scratch stacks reused by Build/Unify/UnifyHead (no allocation per call).
  struct BuildItem {
    Cell t;
    uint64_t slot;
  };
  std::vector<BuildItem> build_stack_;
  std::vector<std::pair<Cell, Cell>> unify_stack_;
  std::vector<std::pair<Cell, Cell>> head_stack_;
  mutable std::vector<std::pair<Cell, Cell>> compare_stack_;

  Program* program_;
  Engine* engine_;
  QueryOptions options_;
  uint64_t query_gen_ = 0;

  Store heap_;
  std::vector<TrailEntry> trail_;
  std::vector<ChoicePoint> cps_;
  std::vector<Cell> args_;
  uint64_t cont_ = kNone;
  // A clause with a one-goal body that TryClause has entered: its goal runs
  // at the next Step, before cont_ (no frame on the heap). Its environment is
  // a GC root. Cleared by Step, Backtrack, HandleThrow and SetGoal.
  const Clause* pend_clause_ = nullptr;
  uint64_t pend_env_ = kNone;
  uint64_t pend_cut_b_ = 0;
  bool started_ = false;
  bool done_ = false;

  Store ball_store_;
  Cell ball_root_;

  std::vector<Collector> collectors_;
  std::vector<std::unique_ptr<Table>> tables_;
  std::unordered_map<std::string, size_t> table_index_;
  std::vector<size_t> table_stack_;  // tables being evaluated, oldest first
  uint64_t table_answers_ = 0;       // total answers added (fixpoint test)

  std::unordered_map<AtomId, uint64_t> bglobals_;
  std::vector<uint64_t> query_vars_;
  std::vector<std::string> captures_;
  std::string out_buf_;
  std::function<void(std::string_view)> redirect_;
  std::shared_ptr<void> stream_table_;

  Predicate* current_pred_ = nullptr;
  uint64_t inferences_ = 0;
  uint64_t next_check_ = 4096;
  uint64_t max_inferences_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point deadline_;
  bool has_deadline_ = false;
  size_t gc_threshold_ = size_t{1} << 20;
  uint64_t gc_runs_ = 0;
  int halt_code_ = -1;
  Predicate* pred_tbl_add_ = nullptr;
  Predicate* pred_tbl_run_ = nullptr;

  // Last, after the hot fields, so that they keep their layout.
  // Buffers of the last finished findall, reused by the next one (large
  // findalls otherwise allocate and fault in their store every time).
  Collector spare_collector_;
  std::vector<Cell> findall_items_;
  std::string variant_key_;  // scratch for $tbl_add (copied only for a new answer)
  struct PredCacheEntry {
    uint64_t key = 0;
    Predicate* pred = nullptr;
  };
  static constexpr size_t kPredCacheSize = 64;
  PredCacheEntry pred_cache_[kPredCacheSize];
  std::set<std::pair<uint64_t, uint64_t>> entered_pairs_;  // EnterPair
  bool occurs_check_call_ = false;                         // inside UnifyWithOccursCheck
  size_t program_bytes_ = 0;      // clauses asserted and atoms made by earlier Run()s
  uint64_t atom_bytes_mark_ = 0;  // ThreadAtomBytes() when this Run() began
  AtomScope atom_scope_;          // the atoms this query interned, released with it
  size_t table_bytes_ = 0;        // cells of all tables' answer stores, in bytes
  std::unordered_map<AtomId, OwnedTerm> local_globals_;
};

}  // namespace somkb::engine::internal
