// SPDX-License-Identifier: BSD-3-Clause
//
// The import is recorded through the knowledge base's API (one som::Writer
// batch, one durable transaction), so it can go into a KB that `somkb serve`
// holds and its perceptions are exactly what reason reads.
#include "somkb/mapping/import_kb.h"

#include <cctype>
#include <cmath>
#include <filesystem>

#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace {

namespace v = som::vocab;
using som::Graph;
using store::Term;

std::string Sanitise(const std::string& s) {
  std::string out;
  for (char c : s)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return out.empty() ? std::string("capture") : out;
}

Term Int(std::size_t n) { return Term::Integer(static_cast<std::int64_t>(n)); }

Status Validate(const ImportReport& report) {
  if (report.poses.size() != report.frames.size()) {
    return InvalidArgumentError("record import: the report has " +
                                std::to_string(report.poses.size()) + " poses for " +
                                std::to_string(report.frames.size()) + " frames");
  }
  for (const auto& p : report.poses) {
    if (!p.matrix().allFinite())
      return InvalidArgumentError("record import: a view pose is not finite");
  }
  for (std::size_t i = 0; i < report.frames.size(); ++i) {
    if (!std::isfinite(report.frames[i].timestamp))
      return InvalidArgumentError("record import: view " + std::to_string(i) +
                                  " has no finite time");
  }
  return Status::Ok();
}

}  // namespace

Status WriteImport(som::Writer& w,
                   const ImportReport& report,
                   const ImportOptions& options,
                   std::string name,
                   ImportRecord* rec) {
  SOMKB_RETURN_IF_ERROR(Validate(report));
  if (name.empty()) name = std::filesystem::path(report.capture_dir).filename().string();
  name = Sanitise(name);
  rec->capture_iri = w.FreshIri(v::kSomkb, "RgbdCapture_" + name);
  // The camera and the map share the capture's (possibly suffixed) name.
  name = rec->capture_iri.substr(v::kSomkb.size() + std::string_view("RgbdCapture_").size());
  rec->camera_iri = w.FreshIri(v::kKnowrob, "Camera_" + name);
  rec->map_iri = w.FreshIri(v::kKnowrob, "SemanticEnvironmentMap_" + name);
  const std::string& cap = rec->capture_iri;
  const std::string& cam = rec->camera_iri;
  w.Individual(cap, v::kSomkbRgbdCapture);
  w.Value(cap, v::kSomkbCaptureFolder, Term::Literal(report.capture_dir));
  w.Value(cap, v::kSomkbCaptureKind, Term::Literal(CaptureKindName(report.kind)));
  w.Value(cap, v::kSomkbViewCount, Int(report.frames.size()));
  w.Value(cap, v::kSomkbSkippedViewCount, Int(report.skipped.size()));
  w.Relation(cap, v::kSomkbUsedCamera, cam);
  w.Relation(cap, v::kSomkbProducedMap, rec->map_iri);
  w.Value(cap, v::kSomkbImportSeconds, Term::Double(report.seconds));
  w.Individual(cam, v::kCamera);
  w.Value(cam, v::kSomkbFocalLengthX, Term::Double(report.intrinsics.fx));
  w.Value(cam, v::kSomkbFocalLengthY, Term::Double(report.intrinsics.fy));
  w.Value(cam, v::kSomkbPrincipalPointX, Term::Double(report.intrinsics.cx));
  w.Value(cam, v::kSomkbPrincipalPointY, Term::Double(report.intrinsics.cy));
  w.Value(cam, v::kSomkbImageWidth, Term::Integer(report.intrinsics.width));
  w.Value(cam, v::kSomkbImageHeight, Term::Integer(report.intrinsics.height));
  // Where the intrinsics came from: a TUM default picked by flag can be the wrong camera.
  if (!report.intrinsics_source.empty())
    w.Value(cam, v::kSomkbIntrinsicsSource, Term::Literal(report.intrinsics_source));
  w.Map(rec->map_iri);
  // Parameters, so an import can be repeated and compared.
  w.Value(cap, v::kSomkbVoxelSize, Term::Double(options.preprocess.voxel_size));
  w.Value(cap, v::kSomkbMergeVoxelSize, Term::Double(options.merge_voxel));
  w.Value(cap, v::kSomkbMinDepth, Term::Double(options.preprocess.min_depth));
  w.Value(cap, v::kSomkbMaxDepth, Term::Double(options.preprocess.max_depth));
  w.Value(cap, v::kSomkbOutlierNeighbours, Term::Integer(options.preprocess.outlier_neighbours));
  w.Value(cap, v::kSomkbOutlierStddev, Term::Double(options.preprocess.outlier_stddev));
  w.Value(cap, v::kSomkbMlsRadius, Term::Double(options.preprocess.mls_radius));
  w.Value(cap, v::kSomkbLoopClosure, Term::Boolean(options.loop_closure));
  w.Value(cap, v::kSomkbUsedPoseGuess, Term::Boolean(options.use_pose_guess));
  // Registration quality.
  std::size_t accepted = 0, loops = 0;
  double rmse_sum = 0;
  for (const auto& p : report.pairs) {
    if (!p.accepted) continue;
    ++accepted;
    loops += p.loop;
    rmse_sum += p.quality.inlier_rmse;
  }
  w.Value(cap, v::kSomkbRegisteredPairCount, Int(accepted));
  w.Value(cap, v::kSomkbLoopPairCount, Int(loops));
  if (accepted)
    w.Value(cap, v::kSomkbMeanInlierRmse, Term::Double(rmse_sum / static_cast<double>(accepted)));
  if (report.ate_rmse >= 0)
    w.Value(cap, v::kSomkbAbsoluteTrajectoryError, Term::Double(report.ate_rmse));
  for (const auto& f : report.written) {
    const std::string ext = std::filesystem::path(f).extension().string();
    if (ext == ".ply" || ext == ".pcd") w.MapFile(rec->map_iri, f);
    if (ext == ".txt") w.Value(cap, v::kSomkbTrajectoryFile, Term::Literal(f));
  }

  // One timed perception of the camera per view; the writer chains them.
  rec->perceptions.resize(report.frames.size());
  for (std::size_t i = 0; i < report.frames.size(); ++i) {
    SOMKB_ASSIGN_OR_RETURN(rec->perceptions[i],
                           w.Perception(cam, report.poses[i], report.frames[i].timestamp));
    const std::string& pt = rec->perceptions[i];
    w.Relation(pt, v::kSomkbPartOfCapture, cap, Graph::kSpatial);
    w.Value(pt, v::kSomkbViewIndex, Int(i), Graph::kSpatial);
    const std::string& file =
        report.frames[i].rgb_path.empty() ? report.frames[i].depth_path : report.frames[i].rgb_path;
    w.Value(pt, v::kSomkbSourceFile, Term::Literal(file), Graph::kSpatial);
  }
  // Quality of each view's registration onto its predecessor.
  for (const auto& p : report.pairs) {
    if (p.loop || p.source >= rec->perceptions.size()) continue;
    const std::string& pt = rec->perceptions[p.source];
    w.Value(pt, v::kSomkbRegistrationFitness, Term::Double(p.quality.fitness), Graph::kSpatial);
    w.Value(pt, v::kSomkbRegistrationInlierRmse, Term::Double(p.quality.inlier_rmse),
            Graph::kSpatial);
    w.Value(pt, v::kSomkbRegistrationOverlap, Term::Double(p.quality.overlap), Graph::kSpatial);
    w.Value(pt, v::kSomkbRegistrationAccepted, Term::Boolean(p.accepted), Graph::kSpatial);
  }
  // Every registered pair, loops included, as its own node: loop quality is
  // what tells a later stage whether the map closed (one node per pair, since
  // a view can be the source of several).
  for (const auto& p : report.pairs) {
    if (p.source >= rec->perceptions.size() || p.target >= rec->perceptions.size()) continue;
    const std::string node =
        w.FreshIri(v::kSomkb, "RegistrationPair_" + name + "_" + std::to_string(p.source) + "_" +
                                  std::to_string(p.target));
    w.Relation(node, v::kRdfType, v::kSomkbRegistrationPair, Graph::kSpatial);
    w.Relation(node, v::kSomkbPartOfCapture, cap, Graph::kSpatial);
    w.Relation(node, v::kSomkbSourceView, rec->perceptions[p.source], Graph::kSpatial);
    w.Relation(node, v::kSomkbTargetView, rec->perceptions[p.target], Graph::kSpatial);
    w.Value(node, v::kSomkbLoopClosure, Term::Boolean(p.loop), Graph::kSpatial);
    w.Value(node, v::kSomkbRegistrationFitness, Term::Double(p.quality.fitness), Graph::kSpatial);
    w.Value(node, v::kSomkbRegistrationInlierRmse, Term::Double(p.quality.inlier_rmse),
            Graph::kSpatial);
    w.Value(node, v::kSomkbRegistrationOverlap, Term::Double(p.quality.overlap), Graph::kSpatial);
    w.Value(node, v::kSomkbRegistrationAccepted, Term::Boolean(p.accepted), Graph::kSpatial);
  }
  return Status::Ok();
}

Result<ImportRecord> RecordImport(reason::KnowledgeBase& kb,
                                  const ImportReport& report,
                                  const ImportOptions& options,
                                  std::string name) {
  ImportRecord rec;
  SOMKB_RETURN_IF_ERROR(kb.Record([&](som::Writer& w) {
    rec = {};
    return WriteImport(w, report, options, name, &rec);
  }));
  return rec;
}

}  // namespace somkb::mapping
