// SPDX-License-Identifier: BSD-3-Clause
//
// The kitchen KB generator: writes semantic object maps of kitchens as RDF, in
// exactly the structure KnowRob's semantic maps use (ias_semantic_map.owl):
// typed individuals with depth/width/height, properPhysicalParts, hingedTo and
// prismaticallyConnectedTo with joint individuals, handles as parts of doors and
// drawers, opening trajectories, and reified timed perceptions
// (SemanticMapPerception -> RotationMatrix3D pose, TimePoint start time,
// latestDetectionOfObject / previousDetectionOfObject). Individuals live in
// KnowRob's namespace, so knowrob:'Cup67' names the demo cup.
//
// Two products:
//  - the fixed demo kitchen (data/kitchen.ttl), described object by object in
//    tools/kitchen_gen/README.md; golden queries are written against it;
//  - generated KBs of N objects with P perceptions each, for benchmarks: the
//    kitchen module repeated on a grid, small objects moving between spots.
//
// Usage from a benchmark:
//   somkb::kitchen_gen::GeneratorOptions opts;
//   opts.num_objects = 10'000;
//   opts.perceptions_per_object = 10;
//   std::ostringstream ttl;
//   SOMKB_ASSIGN_OR_RETURN(auto stats, somkb::kitchen_gen::WriteGeneratedKitchen(opts, ttl));
//
// Output is a pure function of the options: the same options give the same bytes.
// Thread safety: all functions are reentrant (no global state).
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/som/vocabulary.h"

namespace somkb::kitchen_gen {

// KnowRob's namespace: every class, property and generated individual uses it.
inline constexpr std::string_view kKnowrobNs = som::vocab::kKnowrob;
// QUDT unit namespace used for unit-typed literals (see ontology/units.ttl).
inline constexpr std::string_view kUnitNs = som::vocab::kUnit;

// Serialization of the triples.
enum class Format {
  kTurtle,    // prefixed, grouped by subject; what data/kitchen.ttl is
  kNTriples,  // one triple per line, full IRIs; fastest to parse
};

// Knobs of a generated (benchmark) KB.
struct GeneratorOptions {
  uint64_t seed = 1;                // drives where small objects move; same seed, same output
  int64_t num_objects = 100;        // exact number of physical objects (individuals with a pose)
  int perceptions_per_object = 10;  // exact number of perceptions of every object
  int64_t start_time = 1700000000;  // seconds of the first perception (t0)
  int64_t time_step = 600;          // seconds between consecutive perceptions
  Format format = Format::kTurtle;

  // False (and a message naming the field) when a knob is out of range.
  bool IsValid(std::string* error) const;
};

// What a call wrote, so callers and tests can check the knobs took effect.
struct KitchenStats {
  int64_t objects = 0;       // individuals with at least one perception
  int64_t perceptions = 0;   // SemanticMapPerception individuals
  int64_t joints = 0;        // HingedJoint + PrismaticJoint individuals
  int64_t trajectories = 0;  // openingTrajectory individuals
  int64_t modules = 0;       // kitchen modules (1 for the demo)
  int64_t triples = 0;       // triples written
};

// Writes the fixed demo kitchen (the content of data/kitchen.ttl).
Result<KitchenStats> WriteDemoKitchen(std::ostream& out, Format format = Format::kTurtle);

// Writes a generated KB of options.num_objects objects. Module 0 keeps the demo
// names (Cup67, Cupboard1, ...), module k >= 1 appends "_k"; Cup67's newest
// perception is always inside Cupboard1.
Result<KitchenStats> WriteGeneratedKitchen(const GeneratorOptions& options, std::ostream& out);

// Same as above into a file (created or truncated); IOError names the path.
Result<KitchenStats> WriteGeneratedKitchenFile(const GeneratorOptions& options,
                                               const std::filesystem::path& path);
Result<KitchenStats> WriteDemoKitchenFile(const std::filesystem::path& path,
                                          Format format = Format::kTurtle);

}  // namespace somkb::kitchen_gen
