// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/mapping/episode_kb.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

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

// A box reaches the front's plane when it comes this close to it (m).
constexpr double kPlaneSlack = 0.05;

// A map object that the measured front may be, seen in the front's frame:
// its box's rectangle across the front's width (u) and height (v) axes,
// measured from the front's centre, and how much of each rectangle the other
// covers.
struct Candidate {
  std::string iri;
  geometry::OrientedBox box;
  double iou = 0.0;  // 3-D, the front made as deep as the candidate
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  bool in_plane = false;   // its box reaches the front's plane
  double of_theirs = 0.0;  // the share of its rectangle the front covers
  double of_ours = 0.0;    // the share of the front's rectangle it covers
};

// The map's objects that may be the measured front: not containers (a
// drawer's box lies inside its cupboard's) and not handles (they lie inside
// the front they belong to). Each is compared with the front made as deep as
// the candidate is along the front's normal, so that a front the map took for
// a door (a thin board) still matches the drawer the episode found, and the
// other way round.
Result<std::vector<Candidate>> Candidates(const reason::KnowledgeBase& kb,
                                          const MeasuredFront& front) {
  SOMKB_ASSIGN_OR_RETURN(
      auto solutions,
      kb.AskAll("findall(X, rdf_has(_, knowrob:objectActedOn, X), Xs), sort(Xs, Os), "
                "member(O, Os), object_extents(O, D, W, H), current_object_pose(O, P), "
                "\\+ rdfs_individual_of(O, knowrob:'Cupboard'), "
                "\\+ rdfs_individual_of(O, knowrob:'Cabinet-PieceOfFurniture'), "
                "\\+ rdfs_individual_of(O, knowrob:'Handle')"));
  std::vector<Candidate> out;
  const double ours_area = front.width_m * front.height_m;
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
    Candidate c;
    c.iri = o->text;
    c.box = geometry::OrientedBox::FromRowMajor(m, size);
    double depth = 0.0;
    for (int k = 0; k < 3; ++k)
      depth += std::fabs(c.box.pose.linear().col(k).dot(front.normal)) * size(k);
    c.iou = geometry::IoU(c.box, FrontSlab(front, std::max(depth, 1e-3)));
    double n0 = 1e9, n1 = -1e9;
    c.u0 = c.v0 = 1e9;
    c.u1 = c.v1 = -1e9;
    for (const Eigen::Vector3d& q : c.box.Corners()) {
      const Eigen::Vector3d d = q - front.centre;
      c.u0 = std::min(c.u0, d.dot(front.width_axis));
      c.u1 = std::max(c.u1, d.dot(front.width_axis));
      c.v0 = std::min(c.v0, d.dot(front.height_axis));
      c.v1 = std::max(c.v1, d.dot(front.height_axis));
      n0 = std::min(n0, d.dot(front.normal));
      n1 = std::max(n1, d.dot(front.normal));
    }
    c.in_plane = n0 <= kPlaneSlack && n1 >= -kPlaneSlack;
    const double iu = std::min(c.u1, 0.5 * front.width_m) - std::max(c.u0, -0.5 * front.width_m);
    const double iv = std::min(c.v1, 0.5 * front.height_m) - std::max(c.v0, -0.5 * front.height_m);
    const double inter = std::max(iu, 0.0) * std::max(iv, 0.0);
    const double theirs_area = (c.u1 - c.u0) * (c.v1 - c.v0);
    if (theirs_area > 0.0) c.of_theirs = inter / theirs_area;
    if (ours_area > 0.0) c.of_ours = inter / ours_area;
    out.push_back(std::move(c));
  }
  return out;
}

// The container of a part: the interpretation calls a body with doors a
// Cupboard, one holding only drawers a Cabinet-PieceOfFurniture.
Result<std::string> ContainerOf(const reason::KnowledgeBase& kb, const std::string& part) {
  SOMKB_ASSIGN_OR_RETURN(auto wholes,
                         kb.AskAll("rdf_has(C, knowrob:properPhysicalParts, '" + part +
                                   "'), once((rdfs_individual_of(C, knowrob:'Cupboard') ; "
                                   "rdfs_individual_of(C, knowrob:'Cabinet-PieceOfFurniture')))"));
  if (!wholes.empty())
    if (const reason::Value* c = Binding(wholes.front(), "C")) return c->text;
  return std::string();
}

// How the episode's front relates to the map's fronts.
struct Match {
  enum class Kind { kNew, kSame, kMerge, kSplit };
  Kind kind = Kind::kNew;
  Candidate part;                 // kSame, kMerge: the front that becomes the part;
                                  // kSplit: the front the moved part came out of
  std::vector<Candidate> merged;  // kMerge: the other fronts that moved with it
  double r0 = 0, r1 = 0;          // kSplit: the rest's interval along split_axis
  bool split_along_width = true;
};

// Merge: two or more fronts each lie mostly inside the moved front and
// together cover most of it. Split: the moved front lies inside one front
// that reaches well past it (what is left is at least a narrow door wide).
// Otherwise the front of the largest IoU above the threshold is the part.
Match Classify(const std::vector<Candidate>& cands,
               const MeasuredFront& front,
               const EpisodeRecordOptions& o) {
  Match out;
  std::vector<Candidate> inside;
  double covered = 0.0;
  for (const Candidate& c : cands)
    if (c.in_plane && c.of_theirs >= o.merge_inside && c.of_ours >= o.merge_min_share) {
      inside.push_back(c);
      covered += c.of_ours;
    }
  if (inside.size() >= 2 && covered >= o.merge_cover) {
    std::sort(inside.begin(), inside.end(),
              [](const Candidate& a, const Candidate& b) { return a.of_ours > b.of_ours; });
    out.kind = Match::Kind::kMerge;
    out.part = inside.front();
    out.merged.assign(inside.begin() + 1, inside.end());
    return out;
  }
  const Candidate* host = nullptr;
  for (const Candidate& c : cands)
    if (c.in_plane && c.of_ours >= o.split_inside && c.of_theirs <= o.split_max_share &&
        (host == nullptr || c.of_ours > host->of_ours))
      host = &c;
  if (host != nullptr) {
    // The rest: the larger of the host's four strips beyond the front's edges.
    const double hw = 0.5 * front.width_m, hh = 0.5 * front.height_m;
    const double strips[4] = {-hw - host->u0, host->u1 - hw, -hh - host->v0, host->v1 - hh};
    const int k = static_cast<int>(std::max_element(strips, strips + 4) - strips);
    if (strips[k] >= o.split_min_rest_m) {
      out.kind = Match::Kind::kSplit;
      out.part = *host;
      out.split_along_width = k < 2;
      if (k == 0) out.r0 = host->u0, out.r1 = -hw;
      if (k == 1) out.r0 = hw, out.r1 = host->u1;
      if (k == 2) out.r0 = host->v0, out.r1 = -hh;
      if (k == 3) out.r0 = hh, out.r1 = host->v1;
      return out;
    }
  }
  const Candidate* best = nullptr;
  for (const Candidate& c : cands)
    if (c.iou > o.reuse_iou && (best == nullptr || c.iou > best->iou)) best = &c;
  if (best != nullptr) {
    out.kind = Match::Kind::kSame;
    out.part = *best;
  }
  return out;
}

// Every statement about `object` and naming it, and those of its
// perceptions and their pose matrices: what a front absorbed by a merge
// leaves behind. Its parts other than its joints (its handles) are returned
// in `parts` to be hung on the merged front.
void AllAbout(const store::Snapshot& snap,
              const std::string& object,
              std::vector<som::Statement>* out,
              std::vector<std::string>* parts) {
  const auto id = snap.LookupIri(object);
  if (!id) return;
  auto take = [&](const store::QuadPattern& pattern) {
    snap.Scan(pattern, [&](const store::Quad& q) {
      out->push_back({snap.Get(q.s).ToTerm(), snap.Get(q.p).ToTerm(), snap.Get(q.o).ToTerm()});
      return true;
    });
  };
  const auto acted = snap.LookupIri(v::kObjectActedOn);
  const auto occurs = snap.LookupIri(v::kEventOccursAt);
  const auto part_of = snap.LookupIri(v::kProperPhysicalParts);
  // Collected before they are scanned: scans are not nested.
  std::vector<store::TermId> perceptions, matrices;
  if (acted)
    snap.Scan({.p = *acted, .o = *id}, [&](const store::Quad& q) {
      perceptions.push_back(q.s);
      return true;
    });
  if (occurs)
    for (store::TermId pid : perceptions)
      snap.Scan({.s = pid, .p = *occurs}, [&](const store::Quad& q) {
        matrices.push_back(q.o);
        return true;
      });
  for (store::TermId x : perceptions) take({.s = x});
  for (store::TermId x : matrices) take({.s = x});
  if (part_of)
    snap.Scan({.s = *id, .p = *part_of}, [&](const store::Quad& q) {
      const store::Term t = snap.Get(q.o).ToTerm();
      if (t.kind == store::TermKind::kIri) parts->push_back(t.value);
      return true;
    });
  take({.s = *id});
  take({.o = *id});
}

// What the KB states of a part's joints (object_joint/3): every statement
// about each joint and its direction and origin, the statements naming the
// joint, and the part's hingedTo / prismaticallyConnectedTo; and the part's
// dimensions and openingTrajectory link. The episode's replace them rather
// than standing beside them.
struct OldJoints {
  std::vector<som::Statement> statements;
  int count = 0;
  std::vector<std::string> joints;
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
    out.joints.push_back(j->text);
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
  for (const auto& [name, x] : {std::pair<const char*, double>{"merge_inside", merge_inside},
                                {"merge_min_share", merge_min_share},
                                {"merge_cover", merge_cover},
                                {"split_inside", split_inside},
                                {"split_max_share", split_max_share}})
    if (!(x > 0.0 && x <= 1.0))
      return InvalidArgumentError(std::string("episode_kb: ") + name +
                                  " is a share of a front's area and must be in (0, 1]");
  if (!(split_min_rest_m > 0.0))
    return InvalidArgumentError("episode_kb: split_min_rest_m must be positive (e.g. 0.1)");
  return Status::Ok();
}

std::string EpisodeRecordVerb(const EpisodeRecord& record) {
  if (!record.split_from.empty()) return "split from " + record.split_from;
  if (record.merged.empty()) return record.reused ? "confirmed" : "new";
  std::string out = "merged with ";
  for (std::size_t i = 0; i < record.merged.size(); ++i)
    out += (i > 0 ? ", " : "") + record.merged[i];
  return out;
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
  SOMKB_ASSIGN_OR_RETURN(const std::vector<Candidate> cands, Candidates(kb, r.front));
  const Match match = Classify(cands, r.front, options);
  const bool reuse = match.kind == Match::Kind::kSame || match.kind == Match::Kind::kMerge;
  std::string container;
  if (match.kind != Match::Kind::kNew) {
    SOMKB_ASSIGN_OR_RETURN(container, ContainerOf(kb, match.part.iri));
  }
  OldJoints old;
  if (reuse) {
    SOMKB_ASSIGN_OR_RETURN(old, OldJointsOf(kb, match.part.iri));
  }
  // A merge retracts the other fronts whole (their joints, perceptions and
  // every statement naming them); their handles become the part's.
  std::vector<som::Statement> absorbed;
  std::vector<std::string> absorbed_parts;
  for (const Candidate& c : match.merged) {
    SOMKB_ASSIGN_OR_RETURN(OldJoints j, OldJointsOf(kb, c.iri));
    for (som::Statement& st : j.statements) absorbed.push_back(std::move(st));
    std::vector<std::string> parts;
    AllAbout(kb.store().GetSnapshot(), c.iri, &absorbed, &parts);
    for (const std::string& p : parts)
      if (std::find(j.joints.begin(), j.joints.end(), p) == j.joints.end())
        absorbed_parts.push_back(p);
  }
  // A split corrects the rest's size: its box shrinks to the strip beyond
  // the moved front, along the rest's own axis that runs that way.
  geometry::OrientedBox rest = match.part.box;
  std::vector<som::Statement> rest_size;
  if (match.kind == Match::Kind::kSplit) {
    const Eigen::Vector3d along =
        match.split_along_width ? r.front.width_axis : r.front.height_axis;
    const double old_mid = match.split_along_width ? 0.5 * (match.part.u0 + match.part.u1)
                                                   : 0.5 * (match.part.v0 + match.part.v1);
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::fabs(rest.pose.linear().col(i).dot(along)) >
          std::fabs(rest.pose.linear().col(k).dot(along)))
        k = i;
    rest.size(k) = match.r1 - match.r0;
    rest.pose.translation() += (0.5 * (match.r0 + match.r1) - old_mid) * along;
    const store::Snapshot snap = kb.store().GetSnapshot();
    if (const auto id = snap.LookupIri(match.part.iri))
      for (std::string_view p : {v::kDepthOfObject, v::kWidthOfObject, v::kHeightOfObject})
        if (const auto pid = snap.LookupIri(p))
          snap.Scan({.s = *id, .p = *pid}, [&](const store::Quad& q) {
            rest_size.push_back(
                {snap.Get(q.s).ToTerm(), snap.Get(q.p).ToTerm(), snap.Get(q.o).ToTerm()});
            return true;
          });
  }

  double closed_time = r.trajectory.front().timestamp;
  for (const auto& p : r.trajectory) closed_time = std::min(closed_time, p.timestamp);
  // The boxes measured now must be the objects' current ones: their
  // perceptions come after the map's (a simulator's episode clock may start
  // before the capture's).
  double box_time = closed_time;
  if (match.kind != Match::Kind::kNew) {
    SOMKB_ASSIGN_OR_RETURN(auto times,
                           kb.AskAll("rdf_has(P, knowrob:objectActedOn, '" + match.part.iri +
                                     "'), rdf_has(P, knowrob:startTime, T)"));
    for (const auto& sol : times)
      if (const reason::Value* t = Binding(sol, "T"))
        if (const auto secs = v::SecondsOfTimePoint(t->text); secs && *secs >= box_time)
          box_time = *secs + 1e-3;
  }

  EpisodeRecord record;
  const Status written = kb.Record([&](som::Writer& w) -> Status {
    const std::string label = r.part_id.empty() ? std::string("part") : r.part_id;
    record.container_iri = container;
    if (reuse) {
      record.part_iri = match.part.iri;
      record.reused = true;
      record.reuse_iou = match.part.iou;
      record.replaced_joints = old.count;
      for (som::Statement& st : old.statements) w.Retract(std::move(st));
      // The episode corrects the class the map guessed: what slides is a
      // Drawer, what turns a Door.
      const std::string right = drawer ? v::Knowrob("Drawer") : v::Knowrob("Door");
      const std::string wrong = drawer ? v::Knowrob("Door") : v::Knowrob("Drawer");
      w.Retract({store::Term::Iri(record.part_iri), store::Term::Iri(std::string(v::kRdfType)),
                 store::Term::Iri(wrong)});
      w.Relation(record.part_iri, v::kRdfType, right);
      std::set<std::string> seen;
      for (som::Statement& st : absorbed)
        if (seen.insert(st.s.value + '\n' + st.p.value + '\n' + st.o.value).second)
          w.Retract(std::move(st));
      for (const Candidate& c : match.merged) record.merged.push_back(c.iri);
      for (const std::string& h : absorbed_parts) w.Part(record.part_iri, h);
    } else {
      record.part_iri = w.FreshIri(v::kKnowrob, (drawer ? "Drawer_" : "Door_") + label);
      w.Individual(record.part_iri, drawer ? v::Knowrob("Drawer") : v::Knowrob("Door"), label);
      if (match.kind == Match::Kind::kSplit) {
        record.split_from = match.part.iri;
        for (som::Statement& st : rest_size) w.Retract(std::move(st));
        SOMKB_RETURN_IF_ERROR(w.Dimensions(match.part.iri, rest.size));
        SOMKB_RETURN_IF_ERROR(w.Perception(match.part.iri, rest.pose, box_time).status());
        if (!container.empty()) w.Part(container, record.part_iri);
      }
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
                           w.Perception(record.part_iri, box.pose, box_time));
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
