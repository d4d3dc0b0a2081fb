// SPDX-License-Identifier: BSD-3-Clause
//
// Internal state shared by the KnowledgeBase implementation and the foreign
// predicates it registers: what is derived from one store snapshot (schema
// closures, units, computable declarations, the perception timeline and the
// evaluated world states), and the per-query context the predicates receive.
#pragma once

#include <array>
#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "somkb/engine/builtin.h"
#include "somkb/engine/engine.h"
#include "somkb/geometry/world_state.h"
#include "somkb/reason/extension.h"
#include "somkb/reason/persistent_map.h"
#include "somkb/reason/timeline.h"
#include "somkb/reason/units.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"
#include "somkb/store/snapshot.h"
#include "somkb/store/triple_store.h"
#include "somkb/store/write_batch.h"

namespace somkb::reason::internal {

using store::TermId;

inline constexpr std::string_view kKnowrob = som::vocab::kKnowrob;
inline constexpr std::string_view kComputable = som::vocab::kComputable;

// The schema part of the derived state: it changes only when schema triples
// (subclass/subproperty/inverse/transitive/symmetric, computables, units) do.
struct Schema {
  explicit Schema(const store::Snapshot& snap);
  // Adjacency of the schema (ids of IRIs): children and parents.
  std::unordered_map<TermId, std::vector<TermId>> sub_classes, super_classes;
  std::unordered_map<TermId, std::vector<TermId>> sub_props, super_props;
  std::unordered_map<TermId, std::vector<TermId>> inverse_of;
  std::unordered_set<TermId> transitive, symmetric;
  // Computable declarations: target property -> Prolog command names.
  std::unordered_map<TermId, std::vector<std::string>> computables;
  UnitTable units;
};

// Everything the predicates derive from one snapshot (keyed by its version).
// A version made by Next() from the previous one shares all it does not
// change: the schema unless schema triples changed, and the perceptions,
// dimensions and world states of every object a commit left alone.
class Derived {
 public:
  // Built from scratch: the schema now, the perceptions on first use.
  explicit Derived(const store::Snapshot& snap);
  // The derived state of `snap` made from `prev` and the commit between
  // them; nullptr when `snap` is not prev's next version or its delta is
  // not known (then build it from scratch).
  static std::shared_ptr<const Derived> Next(const Derived& prev, const store::Snapshot& snap);

  uint64_t version() const { return version_; }
  const store::Snapshot& snapshot() const { return snap_; }
  const std::shared_ptr<const Schema>& schema() const { return schema_; }

  // The schema tables, as the predicates read them (views of *schema()).
  const std::unordered_map<TermId, std::vector<TermId>>& sub_classes;
  const std::unordered_map<TermId, std::vector<TermId>>& super_classes;
  const std::unordered_map<TermId, std::vector<TermId>>& sub_props;
  const std::unordered_map<TermId, std::vector<TermId>>& super_props;
  const std::unordered_map<TermId, std::vector<TermId>>& inverse_of;
  const std::unordered_set<TermId>& transitive;
  const std::unordered_set<TermId>& symmetric;
  const std::unordered_map<TermId, std::vector<std::string>>& computables;
  const UnitTable& units;

  // Reflexive-transitive closures, in BFS order (the start first).
  std::vector<TermId> Down(const std::unordered_map<TermId, std::vector<TermId>>& edges,
                           TermId start) const;

  // The perception timeline and object dimensions (metres); each version
  // shares the unchanged objects' entries with the version it came from.
  struct Perceptions {
    PerceptionTimeline timeline;
    PersistentMap<Eigen::Vector3d> dims;  // x depth, y width, z height; NaN = not stated
    // Perceived only by TouchPerceptions (opening-trajectory points): they have
    // poses but are no objects of the world state's spatial relations.
    PersistentMap<bool> touch_only;
  };
  const Perceptions& perceptions() const;

  // The world state at time `t` under `semantics`: from the newest start
  // time on the live state (kept up to date perception by perception), at
  // an earlier time the state of its canonical time (cached).
  std::shared_ptr<const geometry::WorldState> WorldAt(double t,
                                                      geometry::Semantics semantics) const;

 private:
  Derived(const store::Snapshot& snap, std::shared_ptr<const Schema> schema);
  // The box `object` has in every world state from time `t` on, if it is in them.
  std::optional<geometry::OrientedBox> BoxAt(const Perceptions& p, uint64_t object, double t) const;
  std::shared_ptr<const geometry::WorldState> BuildWorld(double t,
                                                         geometry::Semantics semantics) const;

  store::Snapshot snap_;
  uint64_t version_ = 0;
  std::shared_ptr<const Schema> schema_;
  mutable std::once_flag perceptions_once_;
  mutable std::shared_ptr<const Perceptions> perceptions_;
  // perceptions_ once it is built: Next() reads it without the once_flag.
  mutable std::atomic<const Perceptions*> perceptions_ready_{nullptr};
  mutable std::mutex worlds_mu_;
  // Past states by (canonical time, semantics); the live one per semantics.
  mutable std::map<std::pair<double, int>, std::shared_ptr<const geometry::WorldState>> worlds_;
  mutable std::array<std::shared_ptr<const geometry::WorldState>, 2> live_;
};

// Atoms of the world states' objects, kept by the KB across versions, and
// all pairs of a relation in a world state made of them, kept per state: an
// all-pairs ask then unifies answers with atoms it need not intern (the
// process-wide atom table's lock, per atom, otherwise serialised the asks of
// every worker behind it) and its answer list is built from a vector
// computed once per snapshot, not per ask.
//
// Thread safety: all members may be called from any thread.
class SpatialAtoms {
 public:
  using AtomPairs = std::vector<std::array<engine::AtomId, 2>>;
  // The atom ToProlog makes of IRI or blank node `id` (interned and pinned:
  // objects are few beside the store's terms, and their ids never change);
  // nullopt for a literal.
  std::optional<engine::AtomId> Atom(const store::Snapshot& snap, TermId id);
  // Every pair of `relation` in `world` as atoms, sorted by their store ids
  // (as WorldState::AllPairs). Kept for the newest few states asked (unless
  // there are more pairs than WorldState keeps), so that asks between two
  // tells share one vector.
  std::shared_ptr<const AtomPairs> AllPairs(
      const std::shared_ptr<const geometry::WorldState>& world,
      geometry::Relation relation,
      const store::Snapshot& snap);
  // Atoms of `ids` into `out` (same order); false if one is a literal.
  bool Atoms(const store::Snapshot& snap,
             const std::vector<uint64_t>& ids,
             std::vector<engine::AtomId>* out);
  // Pairs vectors kept now (tests).
  size_t cached_pairs() const;

 private:
  struct Kept {
    std::weak_ptr<const geometry::WorldState> world;
    const geometry::WorldState* key;
    geometry::Relation relation;
    std::shared_ptr<const AtomPairs> pairs;
  };
  static constexpr size_t kKept = 8;
  mutable std::shared_mutex atoms_mu_;
  std::unordered_map<TermId, engine::AtomId> atoms_;
  mutable std::mutex kept_mu_;
  std::deque<Kept> kept_;  // newest first
};

class KbImpl;

// The context of one query, handed to every foreign predicate; extensions'
// builtins see it as a KbAccess.
struct QueryState final : KbAccess {
  KbImpl* kb = nullptr;
  store::Snapshot snap;
  std::shared_ptr<const Derived> derived;
  double now = 0;  // the query's reference time (AskOptions::time or wall clock)
  geometry::Semantics semantics = geometry::Semantics::kOriented;
  bool isolated = false;    // AskOptions::isolated
  bool read_only = false;   // AskOptions::read_only
  bool file_access = true;  // AskOptions::file_access
  // permission_error(access, source_sink, File) when the ask may not touch files.
  void RefuseFileAccess(engine::CallContext& ctx, const char* name, int arity) const;
  // After the query's own rdf_assert/perceive: see the new store state.
  void Refresh();
  // permission_error(modify, knowledge_base, Name/Arity) for a read-only ask.
  void RefuseWrite(engine::CallContext& ctx, const char* name, int arity) const;

  const store::Snapshot& snapshot() const override { return snap; }
  double reference_time() const override { return now; }
  Status Record(const std::function<Status(som::Writer&)>& write) override;
};

// The QueryState of a foreign predicate's query (inside a ConsultScope, a
// directive's state over the current store).
QueryState& State(engine::CallContext& ctx);

class KbImpl;
// While alive, directives run by this thread's consults use `kb`.
class ConsultScope {
 public:
  explicit ConsultScope(KbImpl* kb);
  ~ConsultScope();
  ConsultScope(const ConsultScope&) = delete;
  ConsultScope& operator=(const ConsultScope&) = delete;

 private:
  KbImpl* previous_;
};

// Thread-safe prefix table (rdf_register_prefix/2).
class Prefixes {
 public:
  Prefixes();
  std::optional<std::string> Expand(std::string_view prefix) const;
  // "prefix:local" with a known prefix expanded; other text (an IRI such as
  // http://..., an unknown prefix) unchanged.
  std::string ExpandIri(std::string_view text) const;
  void Register(std::string prefix, std::string ns);

 private:
  mutable std::shared_mutex mu_;
  std::unordered_map<std::string, std::string> map_;
};

// Registers the RDF predicates (rdf/3,4, rdf_has/3, ...) and the perception,
// spatial and unit predicates into `engine`.
void RegisterRdfBuiltins(engine::Engine& engine);
// rdf_load/1,2, rdf_register_ns/3 and the other semweb predicates needing C++.
void RegisterSemwebBuiltins(engine::Engine& engine);
void RegisterSpatialBuiltins(engine::Engine& engine);

// Text of an RDF resource argument: an atom (IRI), or prefix:local expanded.
// Unbound: nullopt. Throws a Prolog error for other terms / unknown prefixes.
std::optional<std::string> ResourceArg(engine::CallContext& ctx, engine::TermRef t);
// The store id of a bound resource argument; nullopt when unbound. Sets
// *unknown when it is bound but the store has never seen it.
std::optional<TermId> ResourceId(engine::CallContext& ctx, engine::TermRef t, bool* unknown);
// The Prolog form of a store term: IRIs as atoms, blank nodes as '_:label',
// literals as literal(type(T, Lex)), literal(lang(L, Lex)) or literal(Lex).
engine::TermRef ToProlog(engine::CallContext& ctx, TermId id);
// The numeric value of a literal in SI (unit-typed literals converted);
// nullopt when not numeric.
std::optional<double> NumericSi(const QueryState& qs, TermId id);
// A time argument: a number (seconds) or a TimePoint IRI named timepoint_<seconds>.
double TimeArg(engine::CallContext& ctx, engine::TermRef t);
// Seconds encoded in a TimePoint IRI (...#timepoint_1377777000.5); nullopt if not one.
inline std::optional<double> TimeFromIri(std::string_view iri) {
  return som::vocab::SecondsOfTimePoint(iri);
}

// What a som::Writer needs to know of the KB, read from one snapshot.
class SnapshotKbView final : public som::KbView {
 public:
  explicit SnapshotKbView(store::Snapshot snap) : snap_(std::move(snap)) {}
  bool Exists(std::string_view iri) const override;
  std::vector<som::PerceptionRef> PerceptionsOf(std::string_view object) const override;
  std::vector<std::string> LatestDetections(std::string_view object) const override;

 private:
  store::Snapshot snap_;
};

// The store graph IRI of a som graph.
std::string_view GraphIri(som::Graph graph);
// Appends `changes` to `batch`: removals first (of the statement in every
// graph of `snap` that holds it), then additions in their graphs.
void AddChanges(const som::Changes& changes, const store::Snapshot& snap, store::WriteBatch* batch);

// Writes that foreign predicates make (rdf_assert, perceive) go through this.
class KbImpl {
 public:
  virtual ~KbImpl() = default;
  virtual store::TripleStore& store_ref() = 0;
  virtual Prefixes& prefixes() = 0;
  virtual SpatialAtoms& spatial_atoms() = 0;
  virtual std::shared_ptr<const Derived> DerivedFor(const store::Snapshot& snap) const = 0;
  // Perceive as KnowledgeBase::Perceive, serialized with the other writes.
  virtual Result<std::string> PerceiveImpl(std::string_view object,
                                           const std::array<double, 16>& pose,
                                           double time) = 0;
  virtual Status CommitBatch(const store::WriteBatch& batch) = 0;
  // KnowledgeBase::Record, for builtins.
  virtual Status Record(const std::function<Status(som::Writer&)>& write) = 0;
};

}  // namespace somkb::reason::internal
