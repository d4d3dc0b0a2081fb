// SPDX-License-Identifier: BSD-3-Clause
//
// The interpreted map asserted through the KB's writer (one transaction).
// Objects already in the KB are found with the KB's own predicates
// (rdfs_individual_of/2, object_extents/4, current_object_pose/2), so a
// re-import matches against exactly what queries see.
#include "somkb/mapping/interpret_kb.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>

#include "somkb/geometry/oriented_box.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace {

namespace v = som::vocab;
using geometry::OrientedBox;

// The classes interpretation asserts.
const std::string kCupboard = v::Knowrob("Cupboard");
const std::string kCabinet = v::Knowrob("Cabinet-PieceOfFurniture");
const std::string kDrawer = v::Knowrob("Drawer");
const std::string kDoor = v::Knowrob("Door");
const std::string kHandle = v::Knowrob("Handle");
const std::string kCounterTop = v::Knowrob("CounterTop");
const std::string kTable = v::Knowrob("Table-PieceOfFurniture");

// An object to assert: its class, box (KnowRob axes) and what it came from.
struct Planned {
  std::string klass;
  std::string label;
  OrientedBox box;
  std::vector<int> views;
  std::optional<double> confidence;
  std::string iri;  // filled: existing or fresh
  bool existing = false;
};

// An object of an interpretation class already in the KB.
struct Known {
  std::string iri;
  std::string klass;
  OrientedBox box;
  bool taken = false;
};

// The rotation whose columns are KnowRob's x (depth, out of the face), y
// (width) and z (height) from a front-like frame (x width, y up, z out).
Eigen::Matrix3d KnowrobAxesOfFront(const Eigen::Matrix3d& R_front) {
  Eigen::Matrix3d R;
  R.col(0) = R_front.col(2);
  R.col(1) = R_front.col(0);
  R.col(2) = R_front.col(1);
  return R;
}

OrientedBox Box(const Eigen::Matrix3d& R,
                const Eigen::Vector3d& centre,
                const Eigen::Vector3d& size_kr) {
  OrientedBox b;
  b.pose.setIdentity();
  b.pose.linear() = R;
  b.pose.translation() = centre;
  b.size = size_kr;
  b.has_size = true;
  return b;
}

double Number(const reason::Value& x) {
  if (x.kind == reason::Value::Kind::kInteger) return static_cast<double>(x.integer);
  if (x.kind == reason::Value::Kind::kFloat) return x.real;
  return std::numeric_limits<double>::quiet_NaN();
}

// Every individual of `klass` with dimensions and a pose, at its latest
// perception; `direct`: only those typed `klass` itself, not a subclass (a
// generic knowrob:HumanScaleObject is not every cup and cupboard).
Result<std::vector<Known>> KnownOf(const reason::KnowledgeBase& kb,
                                   const std::string& klass,
                                   bool direct = false) {
  reason::AskOptions ask;
  // Far future: the latest perception counts, whatever clock the captures used.
  ask.time = 1e15;
  const std::string typed =
      direct ? "rdf_has(O, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', '" + klass + "')"
             : "rdfs_individual_of(O, '" + klass + "')";
  const std::string goal = typed + ", object_extents(O, D, W, H), current_object_pose(O, P)";
  auto sols = kb.AskAll(goal, ask);
  if (!sols.ok()) return sols.status().WithContext("finding the KB's " + klass + " objects");
  std::vector<Known> out;
  for (const auto& s : *sols) {
    if (s.bindings.size() != 5) continue;
    const auto& pose = s.bindings[4].value;
    if (pose.kind != reason::Value::Kind::kList || pose.args.size() != 16) continue;
    std::array<double, 16> m{};
    for (int i = 0; i < 16; ++i) m[i] = Number(pose.args[i]);
    const Eigen::Vector3d size(Number(s.bindings[1].value), Number(s.bindings[2].value),
                               Number(s.bindings[3].value));
    if (!size.allFinite()) continue;
    Known k;
    k.iri = s.bindings[0].value.text;
    k.klass = klass;
    k.box = OrientedBox::FromRowMajor(m, size);
    out.push_back(std::move(k));
  }
  return out;
}

std::string LocalStem(const std::string& klass) { return std::string(v::LocalName(klass)); }

}  // namespace

Result<MapRecord> RecordSemanticMap(reason::KnowledgeBase& kb,
                                    const SemanticMap& map,
                                    std::string_view map_iri,
                                    double time,
                                    const RecordMapOptions& options) {
  if (map_iri.empty())
    return InvalidArgumentError("record semantic map: the map IRI is empty; give the import's map");
  if (!std::isfinite(time))
    return InvalidArgumentError("record semantic map: the perception time is not finite");
  if (!map.T_world_room.matrix().allFinite())
    return InvalidArgumentError("record semantic map: T_world_room is not finite");
  const std::string stem = options.name.empty() ? std::string("map") : options.name;

  // Plan every object's box first: drawers need their cabinet's depth.
  std::vector<Planned> cabinets(map.cabinets.size()), fronts(map.fronts.size()),
      handles(map.handles.size());
  std::vector<Planned> supports;
  std::vector<int> cabinet_of_front(map.fronts.size(), -1);
  for (std::size_t c = 0; c < map.cabinets.size(); ++c) {
    const Cabinet& cab = map.cabinets[c];
    bool door = false;
    for (int f : cab.fronts) {
      if (f < 0 || static_cast<std::size_t>(f) >= map.fronts.size()) continue;
      cabinet_of_front[f] = static_cast<int>(c);
      door |= map.fronts[f].klass != FrontClass::kDrawer;
      const int plane = map.fronts[f].plane;
      if (plane >= 0 && static_cast<std::size_t>(plane) < map.planes.size())
        for (int view : map.planes[plane].views) cabinets[c].views.push_back(view);
    }
    // KnowRob: a Cupboard is closed by doors; a body holding only drawers is a cabinet.
    cabinets[c].klass = door ? kCupboard : kCabinet;
    cabinets[c].label = door ? "cupboard" : "drawer cabinet";
    cabinets[c].box =
        Box(KnowrobAxesOfFront(cab.T_world_box.linear()), cab.T_world_box.translation(),
            Eigen::Vector3d(cab.size.z(), cab.size.x(), cab.size.y()));
  }
  for (std::size_t f = 0; f < map.fronts.size(); ++f) {
    const Front& fr = map.fronts[f];
    Planned& p = fronts[f];
    const Eigen::Matrix3d R = KnowrobAxesOfFront(fr.T_world_front.linear());
    const Eigen::Vector3d out = fr.T_world_front.linear().col(2);
    double depth = options.door_thickness;
    if (fr.klass == FrontClass::kDrawer) {
      depth = options.drawer_depth;
      if (cabinet_of_front[f] >= 0) depth = map.cabinets[cabinet_of_front[f]].size.z();
    }
    p.klass = fr.klass == FrontClass::kDrawer ? kDrawer : kDoor;
    p.label = fr.klass == FrontClass::kAppliance ? "appliance front"
              : fr.klass == FrontClass::kDrawer  ? "drawer"
                                                 : "door";
    // The box reaches behind the face: a drawer's contents lie in it.
    p.box = Box(R, fr.T_world_front.translation() - out * (depth / 2),
                Eigen::Vector3d(depth, fr.width, fr.height));
    p.confidence = fr.confidence;
    if (fr.plane >= 0 && static_cast<std::size_t>(fr.plane) < map.planes.size())
      p.views = map.planes[fr.plane].views;
  }
  for (std::size_t h = 0; h < map.handles.size(); ++h) {
    const Handle3d& hd = map.handles[h];
    Planned& p = handles[h];
    p.klass = kHandle;
    p.label = hd.bar ? "bar handle" : "knob";
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (hd.front >= 0 && static_cast<std::size_t>(hd.front) < map.fronts.size()) {
      R = KnowrobAxesOfFront(map.fronts[hd.front].T_world_front.linear());
      p.views = fronts[hd.front].views;
    }
    p.box = Box(R, hd.position, Eigen::Vector3d(hd.size.z(), hd.size.x(), hd.size.y()));
    p.confidence = hd.confidence;
  }
  std::vector<int> support_planes;
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const MapPlane& pl = map.planes[i];
    if (pl.klass != PlaneClass::kSupport) continue;
    const Eigen::Vector2d extent = pl.max - pl.min;
    if (!(extent.x() > 0 && extent.y() > 0)) continue;
    const Eigen::Vector2d mid = (pl.min + pl.max) / 2;
    const Eigen::Matrix3d R = pl.T_world_plane.linear();
    const Eigen::Vector3d top = pl.T_world_plane * Eigen::Vector3d(mid.x(), mid.y(), 0);
    Planned p;
    p.box = Box(R, top - R.col(2) * (options.top_thickness / 2),
                Eigen::Vector3d(extent.x(), extent.y(), options.top_thickness));
    // A support plane just above a cabinet's top, over its footprint, is the
    // counter top; any other is a table.
    bool counter = false;
    for (const Cabinet& cab : map.cabinets) {
      const Eigen::Vector3d local = cab.T_world_box.inverse() * top;
      const Eigen::Vector3d half = cab.size / 2;
      if (std::abs(local.x()) <= half.x() + 0.05 && std::abs(local.z()) <= half.z() + 0.1 &&
          local.y() >= half.y() - 0.05 && local.y() <= half.y() + 0.15)
        counter = true;
    }
    p.klass = counter ? kCounterTop : kTable;
    p.label = counter ? "counter top" : "table";
    p.views = pl.views;
    supports.push_back(std::move(p));
    support_planes.push_back(static_cast<int>(i));
  }

  // Objects on the supports: gravity-aligned boxes (KnowRob x = the box's x).
  std::vector<Planned> items(map.objects.size());
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const SurfaceObject& so = map.objects[i];
    Planned& p = items[i];
    p.klass = v::Knowrob(SurfaceObjectClassName(so.klass));
    p.label = so.klass == SurfaceObjectClass::kOther ? "object"
              : so.klass == SurfaceObjectClass::kDinnerPlate
                  ? "plate"
                  : (so.klass == SurfaceObjectClass::kCup ? "cup" : "bottle");
    p.box = Box(so.T_world_box.linear(), so.T_world_box.translation(), so.size);
    p.views = so.views;
    p.confidence = so.confidence;
  }

  // Objects already in the KB, per class, matched greedily by IoU.
  std::vector<Known> known;
  for (const std::string* klass :
       {&kCupboard, &kCabinet, &kDrawer, &kDoor, &kHandle, &kCounterTop, &kTable}) {
    SOMKB_ASSIGN_OR_RETURN(auto k, KnownOf(kb, *klass));
    for (auto& x : k) known.push_back(std::move(x));
  }
  auto match = [&](Planned& p) {
    Known* best = nullptr;
    double best_iou = options.match_iou;
    for (Known& k : known) {
      if (k.taken || k.klass != p.klass) continue;
      // geometry::IoU gives 0 for two identical boxes (coincident faces
      // defeat its clipping), and the same map recorded twice gives exactly
      // those: equal boxes are the same object.
      const bool same =
          k.box.pose.isApprox(p.box.pose, 1e-9) && k.box.size.isApprox(p.box.size, 1e-9);
      const double iou = same ? 1.0 : geometry::IoU(k.box, p.box);
      if (iou > best_iou) {
        best_iou = iou;
        best = &k;
      }
    }
    if (best) {
      best->taken = true;
      p.iri = best->iri;
      p.existing = true;
    }
  };
  for (auto* group : {&cabinets, &fronts, &handles, &supports})
    for (Planned& p : *group) match(p);
  // Small objects: a few centimetres of error already cut a cup's IoU, so
  // the same class standing within half its footprint is the same object.
  std::vector<Known> known_items;
  for (const std::string& klass : {v::Knowrob("Cup"), v::Knowrob("Bottle"),
                                   v::Knowrob("DinnerPlate"), v::Knowrob("HumanScaleObject")}) {
    SOMKB_ASSIGN_OR_RETURN(auto k, KnownOf(kb, klass));
    for (auto& x : k) known_items.push_back(std::move(x));
  }
  for (Planned& p : items) {
    Known* best = nullptr;
    double best_d = std::max(options.object_match_distance, 0.5 * p.box.size.head<2>().minCoeff());
    for (Known& k : known_items) {
      if (k.taken || k.klass != p.klass) continue;
      const double d = (k.box.pose.translation() - p.box.pose.translation()).norm();
      if (d <= best_d) {
        best_d = d;
        best = &k;
      }
    }
    if (best) {
      best->taken = true;
      p.iri = best->iri;
      p.existing = true;
    }
  }

  MapRecord rec;
  rec.map_iri = std::string(map_iri);
  Status st = kb.Record([&](som::Writer& w) -> Status {
    rec.created = rec.reperceived = 0;
    rec.joints.clear();
    w.Map(map_iri);
    SOMKB_ASSIGN_OR_RETURN(rec.room_transform, w.MapTransform(map_iri, "room", map.T_world_room));
    auto write = [&](Planned& p, const std::string& kind) -> Status {
      if (!p.existing) {
        p.iri = w.FreshIri(v::kKnowrob, LocalStem(p.klass) + "_" + stem + "_" + kind);
        w.Individual(p.iri, p.klass, p.label);
        SOMKB_RETURN_IF_ERROR(w.Dimensions(p.iri, p.box.size));
        if (p.confidence) SOMKB_RETURN_IF_ERROR(w.Confidence(p.iri, *p.confidence));
        ++rec.created;
      } else {
        ++rec.reperceived;
      }
      w.InMap(p.iri, map_iri);
      auto perception = w.Perception(p.iri, p.box.pose, time);
      if (!perception.ok())
        return perception.status().WithContext("the perception of " + p.label + " " + kind);
      std::set<int> views(p.views.begin(), p.views.end());
      bool any = false;
      for (int view : views) {
        if (view < 0 || static_cast<std::size_t>(view) >= options.view_evidence.size()) continue;
        w.Evidence(p.iri, options.view_evidence[view]);
        any = true;
      }
      if (!any && !options.capture.empty()) w.Evidence(p.iri, options.capture);
      return Status::Ok();
    };
    for (std::size_t i = 0; i < cabinets.size(); ++i)
      SOMKB_RETURN_IF_ERROR(write(cabinets[i], std::to_string(i)));
    for (std::size_t i = 0; i < fronts.size(); ++i) {
      SOMKB_RETURN_IF_ERROR(write(fronts[i], std::to_string(i)));
      const int c = cabinet_of_front[i];
      if (c < 0) continue;
      const bool fresh = !fronts[i].existing;
      w.Part(cabinets[c].iri, fronts[i].iri);
      if (!fresh) continue;  // its joint hypothesis is in the KB already
      const Front& fr = map.fronts[i];
      const Eigen::Matrix3d& Rf = fr.T_world_front.linear();
      som::JointSpec j;
      j.parent = cabinets[c].iri;
      j.child = fronts[i].iri;
      if (fr.klass == FrontClass::kDrawer) {
        j.kind = som::JointSpec::Kind::kPrismatic;
        j.axis = Rf.col(2);
        j.upper = fronts[i].box.size.x();  // a drawer comes out by at most its depth
      } else if (fr.hinge != HingeSide::kNone) {
        j.kind = som::JointSpec::Kind::kHinged;
        const Eigen::Vector3d c0 = fr.T_world_front.translation();
        if (fr.hinge == HingeSide::kBottom) {
          j.axis = Rf.col(0);
          j.origin = c0 - Rf.col(1) * (fr.height / 2);
        } else {
          // Left/right as seen from in front; x runs to the viewer's right.
          const double side = fr.hinge == HingeSide::kLeft ? -1.0 : 1.0;
          j.axis = Rf.col(1) * side;  // opening outwards is a positive angle
          j.origin = c0 + Rf.col(0) * (side * fr.width / 2);
          j.turn_radius_m = fr.width;
        }
        j.upper = M_PI / 2;
      } else {
        continue;  // a door whose hinge side is unknown: no hypothesis to state
      }
      j.label = "hypothesis from interpretation";
      SOMKB_ASSIGN_OR_RETURN(std::string joint, w.Joint(j));
      SOMKB_RETURN_IF_ERROR(w.Confidence(joint, fr.confidence));
      rec.joints.push_back(std::move(joint));
    }
    for (std::size_t i = 0; i < handles.size(); ++i) {
      SOMKB_RETURN_IF_ERROR(write(handles[i], std::to_string(i)));
      const int f = map.handles[i].front;
      if (f >= 0 && static_cast<std::size_t>(f) < fronts.size())
        w.Part(fronts[f].iri, handles[i].iri);
    }
    for (std::size_t i = 0; i < supports.size(); ++i)
      SOMKB_RETURN_IF_ERROR(write(supports[i], std::to_string(i)));
    for (std::size_t i = 0; i < items.size(); ++i)
      SOMKB_RETURN_IF_ERROR(write(items[i], std::to_string(i)));
    return Status::Ok();
  });
  if (!st.ok()) return st.WithContext("recording the semantic map " + std::string(map_iri));
  auto iris = [](const std::vector<Planned>& group, std::vector<std::string>* out) {
    for (const Planned& p : group) out->push_back(p.iri);
  };
  iris(cabinets, &rec.cabinets);
  iris(fronts, &rec.fronts);
  iris(handles, &rec.handles);
  iris(supports, &rec.supports);
  iris(items, &rec.surface_objects);
  // The support each object stands on (empty when it was not recorded).
  for (const SurfaceObject& so : map.objects) {
    const auto it = std::find(support_planes.begin(), support_planes.end(), so.support);
    rec.surface_object_supports.push_back(
        it == support_planes.end() ? std::string() : rec.supports[it - support_planes.begin()]);
  }
  return rec;
}

Result<SemanticMap> ReadSemanticMap(const reason::KnowledgeBase& kb) {
  SemanticMap map;
  // Interpretation labels an appliance front "appliance front" (its class is knowrob:Door).
  std::set<std::string> appliance;
  {
    reason::AskOptions ask;
    auto sols = kb.AskAll("rdfs_individual_of(O, '" + kDoor +
                              "'), rdf_has(O, 'http://www.w3.org/2000/01/rdf-schema#label', L)",
                          ask);
    if (!sols.ok()) return sols.status().WithContext("reading the KB's door labels");
    for (const auto& s : *sols)
      if (s.bindings.size() == 2 &&
          s.bindings[1].value.ToText().find("appliance front") != std::string::npos)
        appliance.insert(s.bindings[0].value.text);
  }
  // KnowRob box axes (x depth out of the face, y width, z height) back to a
  // front frame (x width, y up, z out); a front's box reaches behind its face.
  auto front_frame = [](const OrientedBox& b) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Matrix3d R = b.pose.linear();
    T.linear().col(0) = R.col(1);
    T.linear().col(1) = R.col(2);
    T.linear().col(2) = R.col(0);
    T.translation() = b.pose.translation() + R.col(0) * (b.size.x() / 2);
    return T;
  };
  for (const std::string* klass : {&kDrawer, &kDoor}) {
    SOMKB_ASSIGN_OR_RETURN(auto known, KnownOf(kb, *klass));
    for (const Known& k : known) {
      Front f;
      f.T_world_front = front_frame(k.box);
      f.width = k.box.size.y();
      f.height = k.box.size.z();
      f.klass = klass == &kDrawer        ? FrontClass::kDrawer
                : appliance.count(k.iri) ? FrontClass::kAppliance
                                         : FrontClass::kDoor;
      map.fronts.push_back(f);
    }
  }
  SOMKB_ASSIGN_OR_RETURN(auto handles, KnownOf(kb, kHandle));
  for (const Known& k : handles) {
    Handle3d h;
    h.position = k.box.pose.translation();
    h.size = Eigen::Vector3d(k.box.size.y(), k.box.size.z(), k.box.size.x());
    map.handles.push_back(h);
  }
  for (const std::string* klass : {&kCupboard, &kCabinet}) {
    SOMKB_ASSIGN_OR_RETURN(auto known, KnownOf(kb, *klass));
    for (const Known& k : known) {
      Cabinet c;
      c.T_world_box = front_frame(k.box);
      c.T_world_box.translation() = k.box.pose.translation();
      c.size = Eigen::Vector3d(k.box.size.y(), k.box.size.z(), k.box.size.x());
      map.cabinets.push_back(c);
    }
  }
  // Objects on supports, by the class interpretation gave them (surface_objects.h).
  for (SurfaceObjectClass c : {SurfaceObjectClass::kCup, SurfaceObjectClass::kBottle,
                               SurfaceObjectClass::kDinnerPlate, SurfaceObjectClass::kOther}) {
    SOMKB_ASSIGN_OR_RETURN(auto known, KnownOf(kb, v::Knowrob(SurfaceObjectClassName(c)), true));
    for (const Known& k : known) {
      SurfaceObject o;
      o.klass = c;
      o.T_world_box = k.box.pose;
      o.size = k.box.size;
      map.objects.push_back(o);
    }
  }
  for (const std::string* klass : {&kCounterTop, &kTable}) {
    SOMKB_ASSIGN_OR_RETURN(auto known, KnownOf(kb, *klass));
    for (const Known& k : known) {
      MapPlane p;
      p.klass = PlaneClass::kSupport;
      p.T_world_plane = k.box.pose;
      p.min = -k.box.size.head<2>() / 2;
      p.max = k.box.size.head<2>() / 2;
      p.area = k.box.size.x() * k.box.size.y();
      map.planes.push_back(p);
    }
  }
  return map;
}

Result<std::vector<std::pair<double, Eigen::Isometry3d>>> ReadCameraTrajectory(
    const reason::KnowledgeBase& kb) {
  reason::AskOptions ask;
  const std::string kr = "http://knowrob.org/kb/knowrob.owl#";
  auto sols = kb.AskAll("rdf_has(_, '" + std::string(v::kSomkbUsedCamera) + "', C), rdf_has(P, '" +
                            kr + "objectActedOn', C), rdf_has(P, '" + kr + "startTime', T)",
                        ask);
  if (!sols.ok()) return sols.status().WithContext("reading the camera's perceptions");
  std::vector<std::pair<double, Eigen::Isometry3d>> out;
  for (const auto& s : *sols) {
    if (s.bindings.size() != 3) continue;
    const std::string& camera = s.bindings[0].value.text;
    const auto t = v::SecondsOfTimePoint(s.bindings[2].value.text);
    if (!t) continue;
    // The pose valid just after the perception's start is that perception's.
    char goal_time[64];
    std::snprintf(goal_time, sizeof goal_time, "%.9f", *t + 1e-6);
    auto pose = kb.AskAll("object_pose_at_time('" + camera + "', " + goal_time + ", Pose)", ask);
    if (!pose.ok())
      return pose.status().WithContext("reading the camera pose at " + std::string(goal_time));
    if (pose->empty() || pose->front().bindings.empty()) continue;
    const auto& m = pose->front().bindings[0].value;
    if (m.kind != reason::Value::Kind::kList || m.args.size() != 16) continue;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) T.matrix()(r, c) = Number(m.args[4 * r + c]);
    if (!T.matrix().allFinite()) continue;
    out.emplace_back(*t, T);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace somkb::mapping
