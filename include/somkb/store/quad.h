// SPDX-License-Identifier: BSD-3-Clause
//
// Quads (subject, predicate, object, graph) as dictionary ids, the patterns
// that select them, and the well-known graphs of the SOM+ knowledge base:
// T (terminology: the ontology), A (assertions), S (space: perceptions,
// poses, time points). Any other IRI names a user graph.
#pragma once

#include <string_view>

#include "somkb/store/term.h"

namespace somkb::store {

inline constexpr std::string_view kTerminologyGraph = "http://somkb.org/graph/T";
inline constexpr std::string_view kAssertionGraph = "http://somkb.org/graph/A";
inline constexpr std::string_view kSpatialGraph = "http://somkb.org/graph/S";

struct Quad {
  TermId s = kAny;
  TermId p = kAny;
  TermId o = kAny;
  TermId g = kAny;
  friend bool operator==(const Quad&, const Quad&) = default;
  friend auto operator<=>(const Quad&, const Quad&) = default;
};

// A pattern over quads: a field equal to kAny matches every term. Note that a
// term the dictionary does not know has no id at all (Lookup returns nullopt);
// never pass kAny in its place, as that would match everything.
struct QuadPattern {
  TermId s = kAny;
  TermId p = kAny;
  TermId o = kAny;
  TermId g = kAny;  // kAny: every graph
  bool Matches(const Quad& q) const {
    return (s == kAny || s == q.s) && (p == kAny || p == q.p) && (o == kAny || o == q.o) &&
           (g == kAny || g == q.g);
  }
};

}  // namespace somkb::store
