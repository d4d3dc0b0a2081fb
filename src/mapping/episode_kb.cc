// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/mapping/episode_kb.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "somkb/geometry/oriented_box.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace {
namespace v = som::vocab;

std::optional<double> Number(const reason::Value& x) {
  if (x.kind == reason::Value::Kind::kFloat) return x.real;
  if (x.kind == reason::Value::Kind::kInteger) return static_cast<double>(x.integer);
  return std::nullopt;
}

const reason::Value* Binding(const reason::Solution& s, std::string_view name) {
  for (const auto& b : s.bindings)
    if (b.name == name) return &b.value;
  return nullptr;
}

// The part's box, closed, in KnowRob's axes: x into the cupboard (depth),
// y along the front's width, z up the front (x = -normal makes it right-handed
// because width_axis = normal x height_axis).
geometry::OrientedBox PartBox(const EpisodeResult& r,
                              bool drawer,
                              const EpisodeRecordOptions& options) {
  const MeasuredFront& f = r.front;
  const double depth =
      drawer ? (f.depth_m > 0.0 ? f.depth_m : options.drawer_depth_m) : options.door_thickness_m;
  geometry::OrientedBox box;
  Eigen::Matrix3d R;
  R.col(0) = -f.normal;
  R.col(1) = f.width_axis;
  R.col(2) = f.height_axis;
  box.pose.linear() = R;
  box.pose.translation() = f.centre - f.normal * (depth / 2.0);
  box.size = Eigen::Vector3d(depth, f.width_m, f.height_m);
  box.has_size = true;
  return box;
}

struct Existing {
  std::string iri;
  double iou = 0.0;
  std::string container;
};

// The map's object whose box overlaps `box` most, above `min_iou`; containers
// (cupboards) are not candidates: a drawer's box lies inside its cupboard's.
Result<std::optional<Existing>> FindExisting(const reason::KnowledgeBase& kb,
                                             const geometry::OrientedBox& box,
                                             double min_iou) {
  SOMKB_ASSIGN_OR_RETURN(
      auto solutions,
      kb.AskAll("findall(X, rdf_has(_, knowrob:objectActedOn, X), Xs), sort(Xs, Os), "
                "member(O, Os), object_extents(O, D, W, H), current_object_pose(O, P), "
                "\\+ rdfs_individual_of(O, knowrob:'Cupboard'), "
                "\\+ rdfs_individual_of(O, knowrob:'Cabinet-PieceOfFurniture')"));
  std::optional<Existing> best;
  for (const auto& s : solutions) {
    const reason::Value* o = Binding(s, "O");
    const reason::Value* p = Binding(s, "P");
    if (o == nullptr || p == nullptr || p->kind != reason::Value::Kind::kList ||
        p->args.size() != 16)
      continue;
    std::array<double, 16> m{};
    bool ok = true;
    for (std::size_t i = 0; i < 16; ++i) {
      const auto x = Number(p->args[i]);
      ok = ok && x.has_value();
      m[i] = x.value_or(0.0);
    }
    Eigen::Vector3d size;
    const char* names[3] = {"D", "W", "H"};
    for (int k = 0; k < 3; ++k) {
      const reason::Value* d = Binding(s, names[k]);
      const auto x = d ? Number(*d) : std::nullopt;
      ok = ok && x.has_value() && std::isfinite(*x);
      size(k) = x.value_or(0.0);
    }
    if (!ok || !(size.prod() > 0.0)) continue;
    const double iou = geometry::IoU(geometry::OrientedBox::FromRowMajor(m, size), box);
    if (iou > min_iou && (!best || iou > best->iou)) best = Existing{o->text, iou, {}};
  }
  if (best) {
    SOMKB_ASSIGN_OR_RETURN(auto wholes,
                           kb.AskAll("rdf_has(C, knowrob:properPhysicalParts, '" + best->iri +
                                     "'), rdfs_individual_of(C, knowrob:'Cupboard')"));
    if (!wholes.empty())
      if (const reason::Value* c = Binding(wholes.front(), "C")) best->container = c->text;
  }
  return best;
}

}  // namespace

Status EpisodeRecordOptions::Validate() const {
  if (!(reuse_iou >= 0.0 && reuse_iou < 1.0))
    return InvalidArgumentError("episode_kb: reuse_iou must be in [0, 1) (the task uses 0.3)");
  if (!(drawer_depth_m > 0.0))
    return InvalidArgumentError("episode_kb: drawer_depth_m must be positive");
  if (!(door_thickness_m > 0.0))
    return InvalidArgumentError("episode_kb: door_thickness_m must be positive");
  return Status::Ok();
}

Result<EpisodeRecord> RecordEpisode(reason::KnowledgeBase& kb,
                                    const EpisodeResult& r,
                                    const EpisodeRecordOptions& options) {
  SOMKB_RETURN_IF_ERROR(options.Validate());
  if (r.trajectory.empty())
    return FailedPreconditionError("episode_kb: episode " + r.dir +
                                   " has no handle trajectory; run ProcessEpisode on it first");
  const bool drawer = r.joint.type == JointModelType::kPrismatic;
  const geometry::OrientedBox box = PartBox(r, drawer, options);
  if (!(box.size.prod() > 0.0) || !box.pose.matrix().allFinite())
    return InvalidArgumentError("episode_kb: episode " + r.dir +
                                " measured no front (width or height 0); nothing to record");
  SOMKB_ASSIGN_OR_RETURN(auto existing, FindExisting(kb, box, options.reuse_iou));

  double closed_time = r.trajectory.front().timestamp;
  for (const auto& p : r.trajectory) closed_time = std::min(closed_time, p.timestamp);

  EpisodeRecord record;
  const Status written = kb.Record([&](som::Writer& w) -> Status {
    const std::string label = r.part_id.empty() ? std::string("part") : r.part_id;
    if (existing) {
      record.part_iri = existing->iri;
      record.reused = true;
      record.reuse_iou = existing->iou;
      record.container_iri = existing->container;
    } else {
      record.part_iri = w.FreshIri(v::kKnowrob, (drawer ? "Drawer_" : "Door_") + label);
      w.Individual(record.part_iri, drawer ? v::Knowrob("Drawer") : v::Knowrob("Door"), label);
    }
    if (record.container_iri.empty()) {
      record.container_iri = w.FreshIri(v::kKnowrob, "Cupboard_" + label);
      w.Individual(record.container_iri, v::Knowrob("Cupboard"), "cupboard of " + label);
      w.Part(record.container_iri, record.part_iri);
    }
    if (!options.map_iri.empty()) {
      w.InMap(record.part_iri, options.map_iri);
      w.InMap(record.container_iri, options.map_iri);
    }
    SOMKB_RETURN_IF_ERROR(w.Dimensions(record.part_iri, box.size));
    SOMKB_ASSIGN_OR_RETURN(record.perception_iri,
                           w.Perception(record.part_iri, box.pose, closed_time));
    if (r.joint.type != JointModelType::kRigid) {
      som::JointSpec joint;
      joint.kind = drawer ? som::JointSpec::Kind::kPrismatic : som::JointSpec::Kind::kHinged;
      joint.parent = record.container_iri;
      joint.child = record.part_iri;
      joint.axis = r.joint.axis;
      if (!drawer) {
        joint.origin = r.joint.origin;
        joint.turn_radius_m = r.joint.radius_m;
      }
      joint.lower = r.joint.lower;
      joint.upper = r.joint.upper;
      SOMKB_ASSIGN_OR_RETURN(record.joint_iri, w.Joint(joint));
    }
    std::vector<som::TrajectoryPoint> points;
    points.reserve(r.trajectory.size());
    for (const auto& p : r.trajectory) points.push_back({p.pose, p.timestamp});
    SOMKB_ASSIGN_OR_RETURN(record.trajectory_iri, w.OpeningTrajectory(record.part_iri, points));
    return Status::Ok();
  });
  if (!written.ok()) return written;
  return record;
}

Result<std::vector<EpisodeOutcome>> ProcessEpisodes(
    reason::KnowledgeBase* kb,
    const std::string& interactions_dir,
    const EpisodeRecordOptions& options,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(interactions_dir, ec))
    return NotFoundError(
        "episodes: " + interactions_dir +
        " is not a folder; a capture's opening episodes are in CAPTURE/interactions");
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(interactions_dir, ec))
    if (e.is_directory()) dirs.push_back(e.path());
  if (ec) return IOError("episodes: listing " + interactions_dir + ": " + ec.message());
  std::sort(dirs.begin(), dirs.end());
  std::vector<EpisodeOutcome> out;
  for (const auto& d : dirs) {
    EpisodeOutcome o;
    o.dir = d.string();
    auto r = ProcessEpisode(o.dir);
    if (!r.ok()) {
      o.status = r.status();
    } else {
      o.result = std::move(r).value();
      if (kb != nullptr) {
        auto rec = RecordEpisode(*kb, *o.result, options);
        if (rec.ok())
          o.record = std::move(rec).value();
        else
          o.status = rec.status();
      }
    }
    out.push_back(std::move(o));
    if (progress) progress(out.size(), dirs.size());
  }
  return out;
}

}  // namespace somkb::mapping
