// SPDX-License-Identifier: BSD-3-Clause
//
// The perception shape matches reason's KnowledgeBase::Perceive (perceive/3):
// the camera is a fresh object per capture, so its detection chain is built
// here in time order within the same batch.
#include "somkb/mapping/import_kb.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <set>

#include "somkb/store/quad.h"
#include "somkb/store/term.h"
#include "somkb/store/triple_store.h"
#include "somkb/store/write_batch.h"

namespace somkb::mapping {
namespace {

constexpr const char* kKnowrob = "http://knowrob.org/kb/knowrob.owl#";
constexpr const char* kRdfType = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type";

std::string Sanitise(const std::string& s) {
  std::string out;
  for (char c : s)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return out.empty() ? std::string("capture") : out;
}

// Seconds as perceive/3 prints them in IRIs: integral values without a
// fraction, others in the shortest form that round-trips.
std::string FormatSeconds(double seconds) {
  char buf[64];
  if (std::floor(seconds) == seconds && std::abs(seconds) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", seconds);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", seconds);
  for (int prec = 1; prec <= 17; ++prec) {
    char tmp[64];
    std::snprintf(tmp, sizeof tmp, "%.*g", prec, seconds);
    if (std::strtod(tmp, nullptr) == seconds) return tmp;
  }
  return buf;
}

}  // namespace

Result<ImportRecord> RecordImport(store::TripleStore& kb,
                                  const ImportReport& report,
                                  const ImportOptions& options,
                                  std::string name) {
  if (report.poses.size() != report.frames.size()) {
    return InvalidArgumentError("record import: the report has " +
                                std::to_string(report.poses.size()) + " poses for " +
                                std::to_string(report.frames.size()) + " frames");
  }
  for (const auto& p : report.poses) {
    if (!p.matrix().allFinite())
      return InvalidArgumentError("record import: a view pose is not finite");
  }
  if (name.empty()) name = std::filesystem::path(report.capture_dir).filename().string();
  name = Sanitise(name);
  const std::string so = kSomkbOntology, ko = kKnowrob;
  const store::Snapshot snap = kb.GetSnapshot();
  for (int n = 2; snap.LookupIri(so + "RgbdCapture_" + name).has_value(); ++n) {
    if (n > 2) name.resize(name.rfind('_'));
    name += "_" + std::to_string(n);
  }
  ImportRecord rec;
  rec.capture_iri = so + "RgbdCapture_" + name;
  rec.camera_iri = ko + "Camera_" + name;
  rec.map_iri = ko + "SemanticEnvironmentMap_" + name;
  using store::Term;
  auto iri = [](const std::string& s) { return Term::Iri(s); };
  const Term type = iri(kRdfType);
  const Term cap = iri(rec.capture_iri);
  const Term cam = iri(rec.camera_iri);
  const Term ga = iri(std::string(store::kAssertionGraph));
  const Term gs = iri(std::string(store::kSpatialGraph));
  store::WriteBatch b;
  auto add = [&](const Term& s, const std::string& p, const Term& o) { b.Add(s, iri(p), o, ga); };
  add(cap, kRdfType, iri(so + "RgbdCapture"));
  add(cap, so + "captureFolder", Term::Literal(report.capture_dir));
  add(cap, so + "captureKind", Term::Literal(CaptureKindName(report.kind)));
  add(cap, so + "viewCount", Term::Integer(static_cast<std::int64_t>(report.frames.size())));
  add(cap, so + "skippedViewCount",
      Term::Integer(static_cast<std::int64_t>(report.skipped.size())));
  add(cap, so + "usedCamera", cam);
  add(cap, so + "producedMap", iri(rec.map_iri));
  add(cap, so + "importSeconds", Term::Double(report.seconds));
  add(cam, kRdfType, iri(ko + "Camera"));
  add(cam, so + "focalLengthX", Term::Double(report.intrinsics.fx));
  add(cam, so + "focalLengthY", Term::Double(report.intrinsics.fy));
  add(cam, so + "principalPointX", Term::Double(report.intrinsics.cx));
  add(cam, so + "principalPointY", Term::Double(report.intrinsics.cy));
  add(cam, so + "imageWidth", Term::Integer(report.intrinsics.width));
  add(cam, so + "imageHeight", Term::Integer(report.intrinsics.height));
  // Where the intrinsics came from: a TUM default picked by flag can be the wrong camera.
  if (!report.intrinsics_source.empty())
    add(cam, so + "intrinsicsSource", Term::Literal(report.intrinsics_source));
  add(iri(rec.map_iri), kRdfType, iri(ko + "SemanticEnvironmentMap"));
  // Parameters, so an import can be repeated and compared.
  add(cap, so + "voxelSize", Term::Double(options.preprocess.voxel_size));
  add(cap, so + "mergeVoxelSize", Term::Double(options.merge_voxel));
  add(cap, so + "minDepth", Term::Double(options.preprocess.min_depth));
  add(cap, so + "maxDepth", Term::Double(options.preprocess.max_depth));
  add(cap, so + "outlierNeighbours", Term::Integer(options.preprocess.outlier_neighbours));
  add(cap, so + "outlierStddev", Term::Double(options.preprocess.outlier_stddev));
  add(cap, so + "mlsRadius", Term::Double(options.preprocess.mls_radius));
  add(cap, so + "loopClosure", Term::Boolean(options.loop_closure));
  add(cap, so + "usedPoseGuess", Term::Boolean(options.use_pose_guess));
  // Registration quality.
  std::size_t accepted = 0, loops = 0;
  double rmse_sum = 0;
  for (const auto& p : report.pairs) {
    if (!p.accepted) continue;
    ++accepted;
    loops += p.loop;
    rmse_sum += p.quality.inlier_rmse;
  }
  add(cap, so + "registeredPairCount", Term::Integer(static_cast<std::int64_t>(accepted)));
  add(cap, so + "loopPairCount", Term::Integer(static_cast<std::int64_t>(loops)));
  if (accepted)
    add(cap, so + "meanInlierRmse", Term::Double(rmse_sum / static_cast<double>(accepted)));
  if (report.ate_rmse >= 0) add(cap, so + "absoluteTrajectoryError", Term::Double(report.ate_rmse));
  for (const auto& f : report.written) {
    const std::string ext = std::filesystem::path(f).extension().string();
    if (ext == ".ply" || ext == ".pcd")
      add(iri(rec.map_iri), ko + "linkToMapFile", Term::Literal(f));
    if (ext == ".txt") add(cap, so + "trajectoryFile", Term::Literal(f));
  }

  // One timed perception of the camera per view, as perceive/3 writes it.
  const std::string local = "Camera_" + name;
  std::set<std::string> used;
  rec.perceptions.resize(report.frames.size());
  for (std::size_t i = 0; i < report.frames.size(); ++i) {
    const double time = report.frames[i].timestamp;
    if (!std::isfinite(time))
      return InvalidArgumentError("record import: view " + std::to_string(i) +
                                  " has no finite time");
    const std::string secs = FormatSeconds(time);
    std::string d = ko + "SemanticMapPerception_" + local + "_" + secs;
    for (int n = 2; used.count(d) || snap.LookupIri(d).has_value(); ++n) {
      d = ko + "SemanticMapPerception_" + local + "_" + secs + "_" + std::to_string(n);
    }
    used.insert(d);
    rec.perceptions[i] = d;
    const std::string m = ko + "RotationMatrix3D_" + d.substr(ko.size() + 22);
    const std::string tp = ko + "timepoint_" + secs;
    const Term pt = iri(d);
    b.Add(pt, type, iri(ko + "SemanticMapPerception"), gs);
    b.Add(pt, iri(ko + "objectActedOn"), cam, gs);
    b.Add(pt, iri(ko + "eventOccursAt"), iri(m), gs);
    b.Add(pt, iri(ko + "startTime"), iri(tp), gs);
    b.Add(iri(tp), type, iri(ko + "TimePoint"), gs);
    b.Add(iri(m), type, iri(ko + "RotationMatrix3D"), gs);
    const Eigen::Matrix4d pose = report.poses[i].matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        b.Add(iri(m), iri(ko + "m" + std::to_string(r) + std::to_string(c)),
              Term::Double(pose(r, c)), gs);
    b.Add(pt, iri(so + "partOfCapture"), cap, gs);
    b.Add(pt, iri(so + "viewIndex"), Term::Integer(static_cast<std::int64_t>(i)), gs);
    const std::string& file =
        report.frames[i].rgb_path.empty() ? report.frames[i].depth_path : report.frames[i].rgb_path;
    b.Add(pt, iri(so + "sourceFile"), Term::Literal(file), gs);
  }
  // Detection chain in time order: previous links and the latest detection.
  std::vector<std::size_t> order(report.frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) {
    return report.frames[a].timestamp < report.frames[c].timestamp;
  });
  for (std::size_t k = 1; k < order.size(); ++k) {
    b.Add(iri(rec.perceptions[order[k]]), iri(ko + "previousDetectionOfObject"),
          iri(rec.perceptions[order[k - 1]]), gs);
  }
  if (!order.empty())
    b.Add(cam, iri(ko + "latestDetectionOfObject"), iri(rec.perceptions[order.back()]), gs);
  // Quality of each view's registration onto its predecessor.
  for (const auto& p : report.pairs) {
    if (p.loop || p.source >= rec.perceptions.size()) continue;
    const Term pt = iri(rec.perceptions[p.source]);
    b.Add(pt, iri(so + "registrationFitness"), Term::Double(p.quality.fitness), gs);
    b.Add(pt, iri(so + "registrationInlierRmse"), Term::Double(p.quality.inlier_rmse), gs);
    b.Add(pt, iri(so + "registrationOverlap"), Term::Double(p.quality.overlap), gs);
    b.Add(pt, iri(so + "registrationAccepted"), Term::Boolean(p.accepted), gs);
  }
  // Every registered pair, loops included, as its own node: loop quality is
  // what tells a later stage whether the map closed (one node per pair, since
  // a view can be the source of several).
  for (std::size_t k = 0; k < report.pairs.size(); ++k) {
    const auto& p = report.pairs[k];
    if (p.source >= rec.perceptions.size() || p.target >= rec.perceptions.size()) continue;
    const Term node = iri(so + "RegistrationPair_" + rec.capture_iri.substr(so.size() + 12) + "_" +
                          std::to_string(p.source) + "_" + std::to_string(p.target));
    b.Add(node, type, iri(so + "RegistrationPair"), gs);
    b.Add(node, iri(so + "partOfCapture"), cap, gs);
    b.Add(node, iri(so + "sourceView"), iri(rec.perceptions[p.source]), gs);
    b.Add(node, iri(so + "targetView"), iri(rec.perceptions[p.target]), gs);
    b.Add(node, iri(so + "loopClosure"), Term::Boolean(p.loop), gs);
    b.Add(node, iri(so + "registrationFitness"), Term::Double(p.quality.fitness), gs);
    b.Add(node, iri(so + "registrationInlierRmse"), Term::Double(p.quality.inlier_rmse), gs);
    b.Add(node, iri(so + "registrationOverlap"), Term::Double(p.quality.overlap), gs);
    b.Add(node, iri(so + "registrationAccepted"), Term::Boolean(p.accepted), gs);
  }
  SOMKB_RETURN_IF_ERROR(kb.Commit(b));
  return rec;
}

}  // namespace somkb::mapping
