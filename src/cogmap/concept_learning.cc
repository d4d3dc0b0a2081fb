// SPDX-License-Identifier: BSD-3-Clause
//
// Concepts learnt while mapping labelled floors.
#include "somkb/cogmap/concept_learning.h"

#include <algorithm>

#include "somkb/cogmap/office_sim.h"

namespace somkb::cogmap {

PlaceConcepts LearnConceptsWhileMapping(unsigned first_seed,
                                        int object_floors,
                                        int structure_floors,
                                        const MapperOptions& options,
                                        std::vector<StructureSample>* samples) {
  PlaceConcepts concepts = LearnConcepts(first_seed, object_floors);
  for (int k = 0; k < structure_floors; ++k) {
    const OfficeFloor floor = MakeOfficeFloor(first_seed + k, 0);
    SimOptions o;
    o.seed = first_seed + k;
    const SimRun run = SimulateRun(floor, o);
    // No concepts while learning them: the mapper only has to find the
    // places and measure them.
    CogMapper mapper(options, nullptr);
    size_t next = 0;
    for (const LaserScan& s : run.scans) {
      mapper.AddScan(s);
      while (next < run.detections.size() && run.detections[next].timestamp <= s.timestamp + 1e-9) {
        mapper.AddDetection(run.detections[next++]);
      }
    }
    mapper.Finish();
    for (const VisitRecord& v : mapper.visits()) {
      // The teacher: the place the robot spent most of the visit in.
      const int best = MostOverlappingVisit(run, v.t_begin, v.t_end);
      if (best < 0) continue;
      const std::string& category = floor.places[run.visits[best].place].category;
      concepts.AddStructure(category, v.structure);
      if (samples != nullptr) {
        samples->push_back({category, v.width, v.elongation, v.doors_sighted});
      }
    }
  }
  return concepts;
}

}  // namespace somkb::cogmap
