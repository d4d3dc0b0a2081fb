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
#include "somkb/store/triple_store.h"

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

// The measured front as a box `depth` deep behind its face.
geometry::OrientedBox FrontSlab(const MeasuredFront& f, double depth) {
  geometry::OrientedBox box;
  box.pose.linear().col(0) = -f.normal;
  box.pose.linear().col(1) = f.width_axis;
  box.pose.linear().col(2) = f.height_axis;
  box.pose.translation() = f.centre - f.normal * (depth / 2.0);
  box.size = Eigen::Vector3d(depth, f.width_m, f.height_m);
  box.has_size = true;
  return box;
}

// The part's box, closed, in KnowRob's axes: x into the cupboard (depth),
// y along the front's width, z up the front (x = -normal makes it right-handed
// because width_axis = normal x height_axis).
geometry::OrientedBox PartBox(const EpisodeResult& r,
                              bool drawer,
                              const EpisodeRecordOptions& options) {
  const MeasuredFront& f = r.front;
  return FrontSlab(f, drawer ? (f.depth_m > 0.0 ? f.depth_m : options.drawer_depth_m)
                             : options.door_thickness_m);
}

struct Existing {
  std::string iri;
  double iou = 0.0;
  std::string container;
};

// The map's object whose box overlaps the measured front most, above
// `min_iou`. Each candidate is compared with the front made as deep as the
// candidate is along the front's normal, so that a front the map took for a
// door (a thin board) still matches the drawer the episode found, and the
// other way round. Containers are not candidates: a drawer's box lies inside
// its cupboard's.
Result<std::optional<Existing>> FindExisting(const reason::KnowledgeBase& kb,
                                             const MeasuredFront& front,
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
    const geometry::OrientedBox theirs = geometry::OrientedBox::FromRowMajor(m, size);
    double depth = 0.0;
    for (int k = 0; k < 3; ++k)
      depth += std::fabs(theirs.pose.linear().col(k).dot(front.normal)) * size(k);
    const double iou = geometry::IoU(theirs, FrontSlab(front, std::max(depth, 1e-3)));
    if (iou > min_iou && (!best || iou > best->iou)) best = Existing{o->text, iou, {}};
  }
  if (best) {
    // The interpretation calls a body with doors a Cupboard, one holding only
    // drawers a Cabinet-PieceOfFurniture; either contains the part.
    SOMKB_ASSIGN_OR_RETURN(
        auto wholes, kb.AskAll("rdf_has(C, knowrob:properPhysicalParts, '" + best->iri +
                               "'), once((rdfs_individual_of(C, knowrob:'Cupboard') ; "
                               "rdfs_individual_of(C, knowrob:'Cabinet-PieceOfFurniture')))"));
    if (!wholes.empty())
      if (const reason::Value* c = Binding(wholes.front(), "C")) best->container = c->text;
  }
  return best;
}

// What the KB states of a part's joints (object_joint/3): every statement
// about each joint and its direction and origin, the statements naming the
// joint, and the part's hingedTo / prismaticallyConnectedTo; and the part's
// dimensions and openingTrajectory link. The episode's replace them rather
// than standing beside them.
struct OldJoints {
  std::vector<som::Statement> statements;
  int count = 0;
};

Result<OldJoints> OldJointsOf(reason::KnowledgeBase& kb, const std::string& part) {
  SOMKB_ASSIGN_OR_RETURN(auto solutions, kb.AskAll("object_joint('" + part + "', J, _)"));
  OldJoints out;
  const store::Snapshot snap = kb.store().GetSnapshot();
  auto take = [&](const store::QuadPattern& pattern, std::vector<store::TermId>* objects) {
    snap.Scan(pattern, [&](const store::Quad& q) {
      out.statements.push_back(
          {snap.Get(q.s).ToTerm(), snap.Get(q.p).ToTerm(), snap.Get(q.o).ToTerm()});
      if (objects != nullptr) objects->push_back(q.o);
      return true;
    });
  };
  auto id = [&](std::string_view iri) { return snap.LookupIri(iri); };
  for (const auto& s : solutions) {
    const reason::Value* j = Binding(s, "J");
    if (j == nullptr) continue;
    const auto joint = id(j->text);
    if (!joint) continue;
    ++out.count;
    for (std::string_view p : {v::kDirection, v::kOrigin}) {
      const auto pid = id(p);
      if (!pid) continue;
      std::vector<store::TermId> hung;
      take({.s = *joint, .p = *pid}, &hung);
      for (store::TermId x : hung)
        if (snap.Get(x).kind == store::TermKind::kIri) take({.s = x}, nullptr);
    }
    take({.s = *joint}, nullptr);
    take({.o = *joint}, nullptr);
  }
  const auto part_id = id(part);
  if (!part_id) return out;
  if (out.count > 0)
    for (std::string_view p : {v::kHingedTo, v::kPrismaticallyConnectedTo})
      if (const auto pid = id(p)) take({.s = *part_id, .p = *pid}, nullptr);
  // The episode's measurement and trajectory replace the map's: one size and
  // one openingTrajectory per part (an earlier trajectory stays, unlinked).
  for (std::string_view p :
       {v::kDepthOfObject, v::kWidthOfObject, v::kHeightOfObject, v::kOpeningTrajectory})
    if (const auto pid = id(p)) take({.s = *part_id, .p = *pid}, nullptr);
  return out;
}

// The container's box where the map has none: the front's rectangle, as deep
// behind it as a cupboard (or the drawer's box, when deeper).
geometry::OrientedBox ContainerBox(const EpisodeResult& r, const EpisodeRecordOptions& options) {
  return FrontSlab(r.front, std::max(options.container_depth_m, r.front.depth_m));
}

}  // namespace

Status EpisodeRecordOptions::Validate() const {
  if (!(reuse_iou >= 0.0 && reuse_iou < 1.0))
    return InvalidArgumentError("episode_kb: reuse_iou must be in [0, 1) (the task uses 0.3)");
  if (!(drawer_depth_m > 0.0))
    return InvalidArgumentError("episode_kb: drawer_depth_m must be positive");
  if (!(door_thickness_m > 0.0))
    return InvalidArgumentError("episode_kb: door_thickness_m must be positive");
  if (!(container_depth_m > 0.0))
    return InvalidArgumentError("episode_kb: container_depth_m must be positive");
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
  SOMKB_ASSIGN_OR_RETURN(auto existing, FindExisting(kb, r.front, options.reuse_iou));
  OldJoints old;
  if (existing) {
    SOMKB_ASSIGN_OR_RETURN(old, OldJointsOf(kb, existing->iri));
  }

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
      record.replaced_joints = old.count;
      for (som::Statement& st : old.statements) w.Retract(std::move(st));
      // The episode corrects the class the map guessed: what slides is a
      // Drawer, what turns a Door.
      const std::string right = drawer ? v::Knowrob("Drawer") : v::Knowrob("Door");
      const std::string wrong = drawer ? v::Knowrob("Door") : v::Knowrob("Drawer");
      w.Retract({store::Term::Iri(record.part_iri), store::Term::Iri(std::string(v::kRdfType)),
                 store::Term::Iri(wrong)});
      w.Relation(record.part_iri, v::kRdfType, right);
    } else {
      record.part_iri = w.FreshIri(v::kKnowrob, (drawer ? "Drawer_" : "Door_") + label);
      w.Individual(record.part_iri, drawer ? v::Knowrob("Drawer") : v::Knowrob("Door"), label);
    }
    if (record.container_iri.empty()) {
      record.container_iri = w.FreshIri(v::kKnowrob, "Cupboard_" + label);
      w.Individual(record.container_iri, v::Knowrob("Cupboard"), "cupboard of " + label);
      w.Part(record.container_iri, record.part_iri);
      const geometry::OrientedBox cbox = ContainerBox(r, options);
      SOMKB_RETURN_IF_ERROR(w.Dimensions(record.container_iri, cbox.size));
      SOMKB_RETURN_IF_ERROR(w.Perception(record.container_iri, cbox.pose, closed_time).status());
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
