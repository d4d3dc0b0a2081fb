// SPDX-License-Identifier: BSD-3-Clause
//
// som::Writer: turns what a producer knows (objects, poses at times,
// dimensions, parts, joints, opening trajectories, evidence, map transforms
// and files) into statements in KnowRob's semantic-map encoding, the one
// reason's predicates read (see reader.h). Every producer writes through it:
// reason's perceive/3, the import, the kitchen generator, interpretation.
//
// The writer never touches a store: it asks a KbView what the KB already
// holds (which IRIs exist, an object's perceptions) and returns Changes that
// the caller applies in one transaction (reason::KnowledgeBase::Tell). Fresh
// IRIs never collide with the view's nor with each other; the detection chain
// (previousDetectionOfObject, latestDetectionOfObject) is kept right over the
// KB's perceptions and the batch's, whatever order perceptions are written in.
//
// Thread safety: a Writer is used by one thread; a KbView must stay valid and
// unchanged while the Writer that uses it is alive.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/store/term.h"

namespace somkb::som {

// The named graph a statement belongs in: A (assertions) or S (space: poses,
// times, dimensions).
enum class Graph { kAssertion, kSpatial };

// One statement to add or remove.
struct Statement {
  store::Term s, p, o;
  Graph graph = Graph::kAssertion;
};

// What a Writer produced: applied as one transaction, removals first.
struct Changes {
  std::vector<Statement> add;
  std::vector<Statement> remove;
  bool empty() const { return add.empty() && remove.empty(); }
};

// A perception already in the KB, as the writer needs to chain to it.
struct PerceptionRef {
  std::string iri;
  double time = 0;                      // seconds of its startTime
  std::optional<std::string> previous;  // its previousDetectionOfObject, if stated
};

// What the writer asks of the KB it writes into.
class KbView {
 public:
  virtual ~KbView() = default;
  // True when `iri` occurs in the KB (so a fresh IRI must not be it).
  virtual bool Exists(std::string_view iri) const = 0;
  // The perceptions whose objectActedOn is `object`, in any order.
  virtual std::vector<PerceptionRef> PerceptionsOf(std::string_view object) const = 0;
  // The objects of `object` latestDetectionOfObject statements (normally 0 or 1).
  virtual std::vector<std::string> LatestDetections(std::string_view object) const = 0;
};

// A KB with nothing in it (a new file, a generator's output).
class EmptyKbView final : public KbView {
 public:
  bool Exists(std::string_view) const override { return false; }
  std::vector<PerceptionRef> PerceptionsOf(std::string_view) const override { return {}; }
  std::vector<std::string> LatestDetections(std::string_view) const override { return {}; }
};

// How a perception is recorded.
struct PerceptionOptions {
  // rdf:type of the perception: knowrob:SemanticMapPerception (objects) or
  // knowrob:TouchPerception (trajectory points), or any other Perception class.
  std::string perception_class;  // empty = SemanticMapPerception
  // Stem of the perception's fresh IRI (default "<class local>_<object local>_<secs>").
  std::string iri_stem;
};

// A HingedJoint (revolute) or PrismaticJoint between a fixed parent and a
// moving child, in the map frame.
struct JointSpec {
  enum class Kind { kHinged, kPrismatic };
  Kind kind = Kind::kHinged;
  std::string iri;                        // empty = fresh knowrob:HingedJoint_<child local>
  std::string parent;                     // the fixed body (a cupboard)
  std::string child;                      // the moving part (a door, a drawer)
  Eigen::Vector3d axis{0, 0, 1};          // unit direction, map frame
  std::optional<Eigen::Vector3d> origin;  // a point on a hinge's axis, map frame (metres)
  double lower = 0;                       // minJointValue: radians (hinged) or metres (prismatic)
  double upper = 0;                       // maxJointValue
  std::optional<double> turn_radius_m;    // hinge axis to handle, when known
  std::string label;
};

// One point of an opening trajectory: where the handle was, and when.
struct TrajectoryPoint {
  Eigen::Isometry3d T_map_point = Eigen::Isometry3d::Identity();
  double time = 0;  // seconds
};

class Writer {
 public:
  // `view` must outlive the writer; it is asked lazily.
  explicit Writer(const KbView& view);

  // An IRI ns + stem that is neither in the KB nor minted by this writer:
  // stem, else stem_2, stem_3, ... (characters outside [A-Za-z0-9_.-] become '_').
  std::string FreshIri(std::string_view ns, std::string_view stem);

  // `iri` a owl:NamedIndividual of `cls`, with an rdfs:label when non-empty.
  void Individual(std::string_view iri, std::string_view cls, std::string_view label = {});
  // Adds `label` as rdfs:label@en.
  void Label(std::string_view iri, std::string_view label);
  // s p o with o an IRI / with o a literal or other term.
  void Relation(std::string_view s,
                std::string_view p,
                std::string_view o,
                Graph graph = Graph::kAssertion);
  void Value(std::string_view s,
             std::string_view p,
             store::Term o,
             Graph graph = Graph::kAssertion);

  // A timed perception of `object` at pose T_map_object at `time` seconds:
  // the perception, its RotationMatrix3D (m00..m33) and TimePoint (S graph),
  // chained into the object's detection history. Returns the perception's IRI;
  // InvalidArgument for a non-finite pose or time.
  Result<std::string> Perception(std::string_view object,
                                 const Eigen::Isometry3d& T_map_object,
                                 double time,
                                 const PerceptionOptions& options = {});
  // Same with a row-major 4x4 matrix (as perceive/3 and the server take it).
  Result<std::string> Perception(std::string_view object,
                                 const std::array<double, 16>& pose_row_major,
                                 double time,
                                 const PerceptionOptions& options = {});

  // Dimensions in metres, KnowRob's axes: depth along the object's x, width
  // along y, height along z (S graph, xsd:double). InvalidArgument when one is
  // negative or not finite.
  Status Dimensions(std::string_view object, double depth_m, double width_m, double height_m);
  // size_xyz_m = (x extent, y extent, z extent) of the object's box.
  Status Dimensions(std::string_view object, const Eigen::Vector3d& size_xyz_m);

  // A SemanticEnvironmentMap individual.
  void Map(std::string_view map, std::string_view label = {});
  // object describedInMap map.
  void InMap(std::string_view object, std::string_view map);
  // whole properPhysicalParts part.
  void Part(std::string_view whole, std::string_view part);

  // The joint individual (typed, connectedTo-Rigidly parent and child,
  // somkb:jointParent/jointChild, direction a Vector, origin a Point3D,
  // min/maxJointValue, turnRadius), child hingedTo / prismaticallyConnectedTo
  // parent, and the joint a properPhysicalParts of the child (object_joint/3).
  // Returns the joint's IRI; InvalidArgument naming the field when the axis is
  // zero, a limit not finite, or parent/child empty.
  Result<std::string> Joint(const JointSpec& joint);

  // object openingTrajectory T, a Trajectory whose pointOnTrajectory are
  // Point3D individuals (xCoord/yCoord/zCoord) each positioned by a
  // TouchPerception (eventOccursAt a RotationMatrix3D, startTime), as
  // KnowRob's maps record them; the earliest is firstPointOnTrajectory.
  // Returns the trajectory's IRI; InvalidArgument when there are no points.
  Result<std::string> OpeningTrajectory(std::string_view object,
                                        const std::vector<TrajectoryPoint>& points);

  // Removes a statement the KB holds (from whichever graph), in the same
  // transaction as what is written: a joint replaced by a learnt one.
  void Retract(Statement statement);

  // somkb:confidence (0..1) of a hypothesis (a class, a joint, a front).
  Status Confidence(std::string_view subject, double confidence);
  // somkb:evidence: what supports subject (a view's perception, a capture).
  void Evidence(std::string_view subject, std::string_view evidence);

  // A named frame of the map (e.g. "room"): map somkb:mapTransform X, X a
  // somkb:Transform with somkb:frameName and the pose of the frame in the map
  // as a RotationMatrix3D via eventOccursAt. Returns X's IRI.
  Result<std::string> MapTransform(std::string_view map,
                                   std::string_view frame_name,
                                   const Eigen::Isometry3d& T_map_frame);
  // knowrob:pathToCadModel / knowrob:linkToMapFile literals.
  void CadModel(std::string_view object, std::string_view path);
  void MapFile(std::string_view map, std::string_view path);

  // The statements so far, with the detection chains of every object
  // perceived in this batch completed. Call once, when the batch is complete:
  // the next batch needs a new Writer over the KB with these Changes applied.
  Changes Take();

 private:
  struct Chain {
    bool loaded = false;
    std::vector<PerceptionRef> existing;
    std::vector<PerceptionRef> added;  // in write order
  };
  Chain& ChainOf(const std::string& object);
  std::string Matrix(std::string_view stem, const Eigen::Matrix4d& m);
  std::string TimePoint(double time);

  const KbView& view_;
  Changes changes_;
  std::set<std::string> minted_;
  std::set<std::string> timepoints_;
  std::map<std::string, Chain> chains_;
};

}  // namespace somkb::som
