// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/som/writer.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "somkb/som/vocabulary.h"

namespace somkb::som {
namespace {

using store::Term;

std::string Sanitise(std::string_view stem) {
  std::string out;
  out.reserve(stem.size());
  for (char c : stem) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    out += ok ? c : '_';
  }
  return out.empty() ? std::string("individual") : out;
}

bool AllFinite(const Eigen::Matrix4d& m) { return m.allFinite(); }

Eigen::Matrix4d FromRowMajor(const std::array<double, 16>& a) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a[static_cast<size_t>(4 * r + c)];
  return m;
}

}  // namespace

Writer::Writer(const KbView& view) : view_(view) {}

std::string Writer::FreshIri(std::string_view ns, std::string_view stem) {
  const std::string base = std::string(ns) + Sanitise(stem);
  std::string iri = base;
  for (int n = 2; minted_.count(iri) != 0 || view_.Exists(iri); ++n) {
    iri = base + "_" + std::to_string(n);
  }
  minted_.insert(iri);
  return iri;
}

void Writer::Individual(std::string_view iri, std::string_view cls, std::string_view label) {
  Relation(iri, vocab::kRdfType, vocab::kOwlNamedIndividual);
  Relation(iri, vocab::kRdfType, cls);
  if (!label.empty()) Label(iri, label);
}

void Writer::Label(std::string_view iri, std::string_view label) {
  Value(iri, vocab::kRdfsLabel, Term::LangLiteral(std::string(label), "en"));
}

void Writer::Relation(std::string_view s, std::string_view p, std::string_view o, Graph graph) {
  changes_.add.push_back(
      {Term::Iri(std::string(s)), Term::Iri(std::string(p)), Term::Iri(std::string(o)), graph});
}

void Writer::Value(std::string_view s, std::string_view p, store::Term o, Graph graph) {
  changes_.add.push_back(
      {Term::Iri(std::string(s)), Term::Iri(std::string(p)), std::move(o), graph});
}

std::string Writer::TimePoint(double time) {
  std::string tp = vocab::TimePointIri(time);
  // Time points are shared by every event at that time, never made fresh.
  if (timepoints_.insert(tp).second) {
    Relation(tp, vocab::kRdfType, vocab::kTimePoint, Graph::kSpatial);
  }
  return tp;
}

std::string Writer::Matrix(std::string_view stem, const Eigen::Matrix4d& m) {
  const std::string iri =
      FreshIri(vocab::kKnowrob, std::string("RotationMatrix3D_") + std::string(stem));
  Relation(iri, vocab::kRdfType, vocab::kRotationMatrix3D, Graph::kSpatial);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      Value(iri, vocab::kMatrixElements[static_cast<size_t>(4 * r + c)], Term::Double(m(r, c)),
            Graph::kSpatial);
    }
  }
  return iri;
}

Writer::Chain& Writer::ChainOf(const std::string& object) {
  Chain& chain = chains_[object];
  if (!chain.loaded) {
    chain.existing = view_.PerceptionsOf(object);
    chain.loaded = true;
  }
  return chain;
}

Result<std::string> Writer::Perception(std::string_view object,
                                       const std::array<double, 16>& pose_row_major,
                                       double time,
                                       const PerceptionOptions& options) {
  const Eigen::Matrix4d m = FromRowMajor(pose_row_major);
  if (!AllFinite(m)) {
    return InvalidArgumentError("perception of <" + std::string(object) +
                                ">: the pose has a non-finite entry; give 16 finite numbers, "
                                "row-major");
  }
  if (!std::isfinite(time)) {
    return InvalidArgumentError("perception of <" + std::string(object) +
                                ">: the time is not a finite number of seconds");
  }
  if (object.empty()) {
    return InvalidArgumentError("perception: the object IRI is empty; name the perceived object");
  }
  const std::string cls = options.perception_class.empty()
                              ? std::string(vocab::kSemanticMapPerception)
                              : options.perception_class;
  const std::string secs = vocab::FormatSeconds(time);
  const std::string local(vocab::LocalName(object));
  const std::string stem = options.iri_stem.empty()
                               ? std::string(vocab::LocalName(cls)) + "_" + local + "_" + secs
                               : options.iri_stem;
  const std::string d = FreshIri(vocab::kKnowrob, stem);
  // The matrix shares the perception's suffix: RotationMatrix3D_<object>_<secs>.
  std::string suffix = d.substr(vocab::kKnowrob.size());
  if (options.iri_stem.empty()) suffix = suffix.substr(vocab::LocalName(cls).size() + 1);
  const std::string mat = Matrix(suffix, m);
  const std::string tp = TimePoint(time);
  Relation(d, vocab::kRdfType, cls, Graph::kSpatial);
  Relation(d, vocab::kObjectActedOn, object, Graph::kSpatial);
  Relation(d, vocab::kEventOccursAt, mat, Graph::kSpatial);
  Relation(d, vocab::kStartTime, tp, Graph::kSpatial);
  ChainOf(std::string(object)).added.push_back({d, time, std::nullopt});
  return d;
}

Result<std::string> Writer::Perception(std::string_view object,
                                       const Eigen::Isometry3d& T_map_object,
                                       double time,
                                       const PerceptionOptions& options) {
  std::array<double, 16> a{};
  const Eigen::Matrix4d& m = T_map_object.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a[static_cast<size_t>(4 * r + c)] = m(r, c);
  return Perception(object, a, time, options);
}

Status Writer::Dimensions(std::string_view object,
                          double depth_m,
                          double width_m,
                          double height_m) {
  const std::pair<std::string_view, double> dims[] = {{vocab::kDepthOfObject, depth_m},
                                                      {vocab::kWidthOfObject, width_m},
                                                      {vocab::kHeightOfObject, height_m}};
  for (const auto& [p, v] : dims) {
    if (!std::isfinite(v) || v < 0) {
      return InvalidArgumentError("dimensions of <" + std::string(object) +
                                  ">: " + std::string(vocab::LocalName(p)) + " is " +
                                  std::to_string(v) + "; give a finite size >= 0 in metres");
    }
  }
  for (const auto& [p, v] : dims) Value(object, p, Term::Double(v), Graph::kSpatial);
  return Status::Ok();
}

Status Writer::Dimensions(std::string_view object, const Eigen::Vector3d& size_xyz_m) {
  return Dimensions(object, size_xyz_m.x(), size_xyz_m.y(), size_xyz_m.z());
}

void Writer::Map(std::string_view map, std::string_view label) {
  Individual(map, vocab::kSemanticEnvironmentMap, label);
}

void Writer::InMap(std::string_view object, std::string_view map) {
  Relation(object, vocab::kDescribedInMap, map);
}

void Writer::Retract(Statement statement) { changes_.remove.push_back(std::move(statement)); }

void Writer::Part(std::string_view whole, std::string_view part) {
  Relation(whole, vocab::kProperPhysicalParts, part);
}

Result<std::string> Writer::Joint(const JointSpec& joint) {
  if (joint.parent.empty() || joint.child.empty()) {
    return InvalidArgumentError(
        "joint: parent and child must both be named (the fixed body and the moving part)");
  }
  if (!joint.axis.allFinite() || joint.axis.norm() < 1e-9) {
    return InvalidArgumentError("joint of <" + joint.child +
                                ">: the axis is zero or not finite; give a direction");
  }
  if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) || joint.lower > joint.upper) {
    return InvalidArgumentError("joint of <" + joint.child +
                                ">: the limits must be finite with lower <= upper");
  }
  if (joint.origin && !joint.origin->allFinite()) {
    return InvalidArgumentError("joint of <" + joint.child + ">: the origin is not finite");
  }
  if (joint.turn_radius_m && !(std::isfinite(*joint.turn_radius_m) && *joint.turn_radius_m >= 0)) {
    return InvalidArgumentError("joint of <" + joint.child +
                                ">: the turn radius must be finite and >= 0 (metres)");
  }
  const bool hinged = joint.kind == JointSpec::Kind::kHinged;
  const std::string_view cls = hinged ? vocab::kHingedJoint : vocab::kPrismaticJoint;
  const std::string iri =
      joint.iri.empty() ? FreshIri(vocab::kKnowrob, std::string(vocab::LocalName(cls)) + "_" +
                                                        std::string(vocab::LocalName(joint.child)))
                        : joint.iri;
  Individual(iri, cls, joint.label);
  Relation(iri, vocab::kConnectedToRigidly, joint.parent);
  Relation(iri, vocab::kConnectedToRigidly, joint.child);
  Relation(iri, vocab::kSomkbJointParent, joint.parent);
  Relation(iri, vocab::kSomkbJointChild, joint.child);
  Value(iri, vocab::kMinJointValue, Term::Double(joint.lower));
  Value(iri, vocab::kMaxJointValue, Term::Double(joint.upper));
  if (joint.turn_radius_m) Value(iri, vocab::kTurnRadius, Term::Double(*joint.turn_radius_m));
  const Eigen::Vector3d axis = joint.axis.normalized();
  const std::string dir =
      FreshIri(vocab::kKnowrob, std::string(vocab::LocalName(iri)) + "_Direction");
  Individual(dir, vocab::kVector);
  Value(dir, vocab::kVectorX, Term::Double(axis.x()));
  Value(dir, vocab::kVectorY, Term::Double(axis.y()));
  Value(dir, vocab::kVectorZ, Term::Double(axis.z()));
  Relation(iri, vocab::kDirection, dir);
  if (joint.origin) {
    const std::string o = FreshIri(vocab::kKnowrob, std::string(vocab::LocalName(iri)) + "_Origin");
    Individual(o, vocab::kPoint3D);
    Value(o, vocab::kXCoord, Term::Double(joint.origin->x()));
    Value(o, vocab::kYCoord, Term::Double(joint.origin->y()));
    Value(o, vocab::kZCoord, Term::Double(joint.origin->z()));
    Relation(iri, vocab::kOrigin, o);
  }
  Relation(joint.child, hinged ? vocab::kHingedTo : vocab::kPrismaticallyConnectedTo, joint.parent);
  Part(joint.child, iri);
  return iri;
}

Result<std::string> Writer::OpeningTrajectory(std::string_view object,
                                              const std::vector<TrajectoryPoint>& points) {
  if (points.empty()) {
    return InvalidArgumentError("opening trajectory of <" + std::string(object) +
                                ">: no points; give at least one handle pose");
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].T_map_point.matrix().allFinite() || !std::isfinite(points[i].time)) {
      return InvalidArgumentError("opening trajectory of <" + std::string(object) + ">: point " +
                                  std::to_string(i) + " has a non-finite pose or time");
    }
  }
  const std::string local(vocab::LocalName(object));
  const std::string traj = FreshIri(vocab::kKnowrob, "OpeningTrajectory_" + local);
  Individual(traj, vocab::kTrajectory);
  Relation(object, vocab::kOpeningTrajectory, traj);
  size_t first = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    if (points[i].time < points[first].time) first = i;
  }
  const std::string traj_local(vocab::LocalName(traj));
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string p = FreshIri(vocab::kKnowrob, traj_local + "_P" + std::to_string(i));
    Individual(p, vocab::kPoint3D);
    Relation(p, vocab::kRdfType, vocab::kPointOnTrajectory);
    const Eigen::Vector3d t = points[i].T_map_point.translation();
    Value(p, vocab::kXCoord, Term::Double(t.x()));
    Value(p, vocab::kYCoord, Term::Double(t.y()));
    Value(p, vocab::kZCoord, Term::Double(t.z()));
    Relation(traj, vocab::kPointOnTrajectoryProp, p);
    if (i == first) Relation(traj, vocab::kFirstPointOnTrajectory, p);
    PerceptionOptions po;
    po.perception_class = std::string(vocab::kTouchPerception);
    SOMKB_ASSIGN_OR_RETURN(std::string touch,
                           Perception(p, points[i].T_map_point, points[i].time, po));
    (void)touch;
  }
  return traj;
}

Status Writer::Confidence(std::string_view subject, double confidence) {
  if (!(confidence >= 0 && confidence <= 1)) {
    return InvalidArgumentError("confidence of <" + std::string(subject) + "> is " +
                                std::to_string(confidence) + "; give a value in [0, 1]");
  }
  Value(subject, vocab::kSomkbConfidence, Term::Double(confidence));
  return Status::Ok();
}

void Writer::Evidence(std::string_view subject, std::string_view evidence) {
  Relation(subject, vocab::kSomkbEvidence, evidence);
}

Result<std::string> Writer::MapTransform(std::string_view map,
                                         std::string_view frame_name,
                                         const Eigen::Isometry3d& T_map_frame) {
  if (!T_map_frame.matrix().allFinite()) {
    return InvalidArgumentError("map transform '" + std::string(frame_name) + "' of <" +
                                std::string(map) + "> is not finite");
  }
  const std::string x = FreshIri(vocab::kSomkb, "Transform_" + std::string(vocab::LocalName(map)) +
                                                    "_" + std::string(frame_name));
  Individual(x, vocab::kSomkbTransform);
  Value(x, vocab::kSomkbFrameName, Term::Literal(std::string(frame_name)));
  Relation(map, vocab::kSomkbMapTransform, x);
  const std::string mat = Matrix(vocab::LocalName(x), T_map_frame.matrix());
  Relation(x, vocab::kEventOccursAt, mat, Graph::kSpatial);
  return x;
}

void Writer::CadModel(std::string_view object, std::string_view path) {
  Value(object, vocab::kPathToCadModel, Term::Literal(std::string(path)));
}

void Writer::MapFile(std::string_view map, std::string_view path) {
  Value(map, vocab::kLinkToMapFile, Term::Literal(std::string(path)));
}

Changes Writer::Take() {
  auto add_link = [&](const std::string& s, std::string_view p, const std::string& o) {
    Relation(s, p, o, Graph::kSpatial);
  };
  for (auto& [object, chain] : chains_) {
    if (chain.added.empty()) continue;
    // Old perceptions first at equal times: a new one at the same second
    // follows them, as it was written later.
    struct Item {
      const PerceptionRef* ref;
      bool is_new;
      size_t order;
    };
    std::vector<Item> all;
    for (size_t i = 0; i < chain.existing.size(); ++i)
      all.push_back({&chain.existing[i], false, i});
    for (size_t i = 0; i < chain.added.size(); ++i)
      all.push_back({&chain.added[i], true, chain.existing.size() + i});
    std::stable_sort(all.begin(), all.end(), [](const Item& a, const Item& b) {
      if (a.ref->time != b.ref->time) return a.ref->time < b.ref->time;
      return a.order < b.order;
    });
    for (size_t k = 1; k < all.size(); ++k) {
      const PerceptionRef& cur = *all[k].ref;
      const std::string& prev = all[k - 1].ref->iri;
      if (!all[k].is_new && cur.previous == prev) continue;
      if (!all[k].is_new && cur.previous) {
        changes_.remove.push_back({Term::Iri(cur.iri),
                                   Term::Iri(std::string(vocab::kPreviousDetectionOfObject)),
                                   Term::Iri(*cur.previous), Graph::kSpatial});
      }
      add_link(cur.iri, vocab::kPreviousDetectionOfObject, prev);
    }
    const std::string& latest = all.back().ref->iri;
    bool stated = false;
    for (const std::string& l : view_.LatestDetections(object)) {
      if (l == latest) {
        stated = true;
        continue;
      }
      changes_.remove.push_back({Term::Iri(object),
                                 Term::Iri(std::string(vocab::kLatestDetectionOfObject)),
                                 Term::Iri(l), Graph::kSpatial});
    }
    if (!stated) add_link(object, vocab::kLatestDetectionOfObject, latest);
  }
  chains_.clear();
  timepoints_.clear();
  Changes out = std::move(changes_);
  changes_ = {};
  return out;
}

}  // namespace somkb::som
