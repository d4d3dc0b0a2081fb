// SPDX-License-Identifier: BSD-3-Clause
//
// A simulator of office floors for the cognitive map: a corridor with rooms
// on both sides, one door each, furniture and the paper's objects (xerox,
// carton, logitech, elrob, tea, chair, mug, shelf, table, book, copier,
// cartridge) drawn per place category. A robot drives the corridor into every
// room (turning on the spot in its middle), writes 2-D laser scans (CARMEN
// FLASER), noisy stereo object detections and the truth; a second pass moves
// two movable objects per room and revisits, with rooms first seen then.
// The simulated recogniser reports only the objects of the place the robot is
// in: seeing objects of the next place through a door is not modelled.
//
// Thread safety: pure functions of their options (same seed, same bytes).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/cogmap/concepts.h"
#include "somkb/cogmap/laser_doors.h"

namespace somkb::cogmap {

// One object detection: a point in the camera's optical frame with its
// covariance and the recogniser's existence belief.
struct ObjectDetection {
  double timestamp = 0;  // s; the pose is that of the latest scan at or before it
  std::string type;
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();  // m, optical frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double existence = 1;
  int truth_id = -1;  // simulator object id; -1 when unknown
};

struct SimObject {
  int id = 0;
  std::string type;
  int place = 0;                                       // index into OfficeFloor::places
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, map frame
  bool movable = true;
};

struct SimPlace {
  std::string id;        // "C" for the corridor, "R1".. for rooms
  std::string category;  // corridor, office, kitchen, printer_room
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // box, map frame
  int door = -1;  // index into OfficeFloor::doors (rooms)
};

struct SimDoor {
  std::string id;
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  // jambs
  double width = 0;
  int between[2] = {0, 0};  // place indices (corridor first)
};

struct Segment2 {
  Eigen::Vector2d a, b;
};

struct OfficeFloor {
  std::vector<SimPlace> places;  // places[0] is the corridor
  std::vector<SimDoor> doors;
  std::vector<Segment2> walls;     // walls and furniture outlines (what the laser sees)
  std::vector<SimObject> objects;  // as at the start
};

// A stretch of the run spent in one place.
struct SimVisit {
  int place = 0;  // index into OfficeFloor::places
  double t_begin = 0, t_end = 0;
  int pass = 1;
  bool first = true;  // the place had not been visited before
};

struct SimOptions {
  unsigned seed = 1;
  int rooms = 0;           // 0: 5 to 8 chosen by the seed
  int novel_rooms = 1;     // rooms left out of the first pass (seen first on the second)
  int moved_per_room = 2;  // movable objects displaced before the second pass
  bool second_pass = true;
  double step = 0.15;                  // m per scan when driving
  double turn_step_deg = 15;           // per scan when turning
  double scan_period = 0.2;            // s
  int beams = 181;                     // over 180 degrees
  double range_sigma = 0.01;           // m
  double detection_probability = 0.5;  // per scan while an object is in view
  double camera_range = 4.5;           // m
  double camera_half_fov_deg = 30;
};

struct SimRun {
  OfficeFloor floor;
  std::vector<LaserScan> scans;
  std::vector<ObjectDetection> detections;
  std::vector<SimVisit> visits;
  std::vector<SimObject> objects_second_pass;  // after the moves
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
};

// P(type present | category) the simulator draws each place's objects from
// (exposed so that the figures can compare a classifier with the one that
// knows the truth).
const std::map<std::string, std::map<std::string, double>>& SimOccurrence();
// The share of each category among the simulated rooms (the corridor aside).
const std::map<std::string, double>& SimRoomCategoryShare();

// A random floor of the given seed (rooms == 0: 5 to 8).
OfficeFloor MakeOfficeFloor(unsigned seed, int rooms);
// The paper's five places: the office SV (shelf, copier, carton, table,
// logitech, cartridge), the corridor (book, cartridge, elrob, mug, tea) and
// three more rooms, along a corridor.
OfficeFloor MakePaperFloor();

// Drives the robot through `floor` (see the header comment).
SimRun SimulateRun(const OfficeFloor& floor, const SimOptions& options);
// The simulated visit that overlaps [t_begin, t_end] most (its index in
// run.visits), or -1 if none does: the truth a mapper's visit is scored against.
int MostOverlappingVisit(const SimRun& run, double t_begin, double t_end);

// Place concepts from the truth of `floors` labelled floors (seeds
// first_seed, first_seed + 1, ...): what a robot told each place's category
// while mapping would count.
PlaceConcepts LearnConcepts(unsigned first_seed, int floors);

// Writes DIR/log.carmen (FLASER lines), DIR/detections.txt, DIR/truth.json and
// DIR/concepts.txt (`concepts`); DIR is created.
Status WriteRun(const SimRun& run, const PlaceConcepts& concepts, const std::string& dir);

// Reads a detections file ("MOUNT tx ty tz qw qx qy qz" and "DETECTION t type x
// y z cxx cxy cxz cyy cyz czz existence truth_id" lines); `mount` receives the
// camera mount (DefaultCameraMount() when the file has none).
Result<std::vector<ObjectDetection>> ReadDetections(const std::string& path,
                                                    Eigen::Isometry3d* mount);

// Nearest hit of the ray from `origin` along `dir` (unit) on `walls`; +inf if none.
double CastRay(const std::vector<Segment2>& walls,
               const Eigen::Vector2d& origin,
               const Eigen::Vector2d& dir);

}  // namespace somkb::cogmap
