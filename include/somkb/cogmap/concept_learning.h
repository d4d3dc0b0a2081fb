// SPDX-License-Identifier: BSD-3-Clause
//
// Place concepts learnt while mapping labelled simulated floors: the object
// occurrences per category (as LearnConcepts counts them from the truth) and
// the laser structure of every visit, from the mapper run over each floor
// with the teacher naming the category of the place it is in.
//
// Thread safety: a pure function of its arguments.
#pragma once

#include <string>
#include <vector>

#include "somkb/cogmap/concepts.h"
#include "somkb/cogmap/mapper.h"

namespace somkb::cogmap {

// One visit's structure as mapped, with the teacher's category.
struct StructureSample {
  std::string category;
  double width = 0;
  double elongation = 1;
  int doors = 0;
};

// Concepts from labelled floors (seeds first_seed, first_seed + 1, ...):
// LearnConcepts' object counts over `object_floors` of them, plus the
// structure bins of each visit of the first `structure_floors`, mapped (each
// a simulated run: the costly part), under its true category. `samples`
// (optional) receives every mapped visit's values.
PlaceConcepts LearnConceptsWhileMapping(unsigned first_seed,
                                        int object_floors,
                                        int structure_floors,
                                        const MapperOptions& options = {},
                                        std::vector<StructureSample>* samples = nullptr);

}  // namespace somkb::cogmap
