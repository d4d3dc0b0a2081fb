// SPDX-License-Identifier: BSD-3-Clause
//
// MapView: what the web page draws, read through a Backend's asks (the KB's
// map, perception and articulation predicates), so that it shows exactly
// what a client asking the KB would see: the objects with class, label, box
// and pose at a time, parts, joint and opening trajectory; the map files the
// KB points to (a mesh through knowrob:pathToCadModel, else the merged cloud
// through knowrob:linkToMapFile); the times of the perceptions to replay.
#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/server/backend.h"

namespace somkb::server {

// The limits of the asks behind a view (as the server's for its clients).
struct MapViewLimits {
  std::chrono::milliseconds timeout{10'000};
  uint64_t max_inferences = 0;    // 0: the backend's default
  uint64_t max_memory_bytes = 0;  // 0: the backend's default
};

// A file of the map the page may load: kind "mesh" (pathToCadModel: .glb/.gltf/.ply)
// or "cloud" (linkToMapFile: .ply).
struct MapFile {
  std::string map;   // the map individual's IRI
  std::string kind;  // "mesh" or "cloud"
  std::string path;  // as the KB states it
};

// The objects of the KB at `time` (unset: now), a JSON array of
//   {"iri","class","label","box":{"size":[x,y,z]} | null,
//    "pose":[16 numbers, row-major] | null (not perceived by then),
//    "parts":[IRI...], "joint":{...} | null, "trajectory":[[x,y,z]...]}
// where "joint" is the joint that moves the object (hinged or prismatic):
//   {"iri","type","parent","axis":[x,y,z]|null,"origin":[x,y,z]|null,
//    "min","max","radius" (numbers or null)}.
Result<nlohmann::json> MapObjects(Backend& backend,
                                  std::optional<double> time,
                                  const MapViewLimits& limits);

// The maps, their files, the perception times and the capture camera's views
// (at most 200, evenly spaced; the optical axis as "forward"):
//   {"maps":[{"iri","label"}], "files":[{"map","kind","url","name"}], "times":[s...],
//    "views":[{"position":[x,y,z],"forward":[x,y,z]}...]}
// `files` receives the files in the order their URLs (/map/files/N) number them.
Result<nlohmann::json> MapSummary(Backend& backend,
                                  const MapViewLimits& limits,
                                  std::vector<MapFile>* files);

}  // namespace somkb::server
