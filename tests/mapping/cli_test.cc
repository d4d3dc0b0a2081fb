// SPDX-License-Identifier: BSD-3-Clause
//
// The `somkb simulate` and `somkb import` commands as a user runs them: the
// real executable in a temporary folder, on a pipe and on a pseudo-terminal.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mapping/test_util.h"
#include "somkb/mapping/capture.h"
#include "somkb/sim/simulator.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;

using sim::SimulateCapture;
using sim::SimulatorOptions;
using somkb::mapping::test_support::TempDir;

struct CmdResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, interleaved as written
};

void ReadAll(int fd, std::string& into) {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      into.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EOF, or EIO once the pty's child side is closed
    }
  }
}

[[noreturn]] void Exec(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  _exit(127);
}

// Runs somkb with `args`, stdout+stderr on a pipe (terminal = false) or on a
// pseudo-terminal (terminal = true, as a user's shell would).
CmdResult Somkb(const std::vector<std::string>& args, bool terminal = false) {
  std::vector<std::string> all = {SOMKB_CLI_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  CmdResult run;
  pid_t pid = -1;
  int fd = -1;
  if (terminal) {
    pid = ::forkpty(&fd, nullptr, nullptr, nullptr);
    if (pid == 0) Exec(all);
  } else {
    int p[2];
    if (::pipe(p) != 0) return run;
    pid = ::fork();
    if (pid == 0) {
      ::dup2(p[1], 1);
      ::dup2(p[1], 2);
      ::close(p[0]);
      ::close(p[1]);
      Exec(all);
    }
    ::close(p[1]);
    fd = p[0];
  }
  if (pid < 0) return run;
  ReadAll(fd, run.out);
  ::close(fd);
  int status = 0;
  ::waitpid(pid, &status, 0);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

std::size_t Lines(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

std::size_t FilesIn(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

const std::vector<std::string> kSmallImage = {"--width", "160",    "--height", "120",
                                              "--fx",    "131.25", "--fy",     "131.25",
                                              "--cx",    "79.5",   "--cy",     "59.5"};

TEST(SomkbCli, SimulateWritesTheTumLayoutWithTruthAndEpisodes) {
  TempDir dir("simulate");
  const fs::path out = dir.path() / "kitchen";
  std::vector<std::string> args = {"simulate", "--seed",     "11",        "--frames",
                                   "3",        "--cabinets", "3",         "--interactions",
                                   "1",        "--out",      out.string()};
  args.insert(args.end(), kSmallImage.begin(), kSmallImage.end());
  const CmdResult r = Somkb(args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote 3 frames"), std::string::npos) << r.out;
  for (const char* f :
       {"rgb.txt", "depth.txt", "groundtruth.txt", "odometry.txt", "camera.json", "truth.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  EXPECT_EQ(FilesIn(out / "rgb"), 3u);
  EXPECT_EQ(FilesIn(out / "depth"), 3u);
  EXPECT_EQ(Lines(out / "rgb.txt"), 3u);
  EXPECT_EQ(Lines(out / "groundtruth.txt"), 3u);
  EXPECT_EQ(Lines(out / "odometry.txt"), 3u);
  ASSERT_TRUE(fs::is_directory(out / "interactions"));
  std::size_t episodes = 0;
  for (const auto& e : fs::directory_iterator(out / "interactions")) {
    ASSERT_TRUE(e.is_directory());
    ++episodes;
    EXPECT_GT(std::distance(fs::recursive_directory_iterator(e.path()),
                            fs::recursive_directory_iterator()),
              2);
  }
  EXPECT_EQ(episodes, 1u);
  // The printed episode names the folder that was written.
  EXPECT_NE(r.out.find("episode interactions/"), std::string::npos) << r.out;
  // And the pipeline's reader takes the folder as the simulator's.
  auto cap = Capture::Open(out.string());
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->kind(), CaptureKind::kSimulator);
  EXPECT_EQ(cap->size(), 3u);
  EXPECT_EQ(cap->intrinsics().width, 160);
}

TEST(SomkbCli, SimulateRefusesBadKnobsBeforeWritingAnything) {
  TempDir dir("badknobs");
  const fs::path out = dir.path() / "never";
  struct Case {
    std::vector<std::string> knob;
    std::string named;  // what the message must mention
  };
  const std::vector<Case> cases = {
      {{"--cabinets", "0"}, "cabinets"},    {{"--room-width", "-3"}, "room_width"},
      {{"--frames", "-2"}, "frames"},       {{"--width", "0"}, "image size"},
      {{"--odom-drift", "-1"}, "odom"},     {{"--path", "spiral"}, "spiral"},
      {{"--png-compression", "12"}, "png"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"simulate", "--frames", "2", "--out", out.string()};
    args.insert(args.end(), c.knob.begin(), c.knob.end());
    const CmdResult r = Somkb(args);
    EXPECT_NE(r.exit_code, 0) << c.knob[0] << ": " << r.out;
    EXPECT_NE(r.out.find(c.named), std::string::npos) << c.knob[0] << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.knob[0] << ": the output folder was created";
  }
  // An output folder that cannot be made: the message says why, nothing is touched.
  std::ofstream(dir.path() / "file") << "x";
  const CmdResult r =
      Somkb({"simulate", "--frames", "1", "--out", (dir.path() / "file" / "cap").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find((dir.path() / "file").string()), std::string::npos) << r.out;
  EXPECT_EQ(FilesIn(dir.path()), 1u);
}

// A 3-view simulated capture, made in-process (fast, small images).
fs::path SmallCapture(const fs::path& where) {
  SimulatorOptions o;
  o.out = (where / "cap").string();
  o.frames = 3;
  o.kitchen.seed = 4;
  o.kitchen.cabinets = 3;
  o.intrinsics.width = 160;
  o.intrinsics.height = 120;
  o.intrinsics.fx = o.intrinsics.fy = 131.25;
  o.intrinsics.cx = 79.5;
  o.intrinsics.cy = 59.5;
  o.interactions = 0;
  auto s = SimulateCapture(o);
  EXPECT_TRUE(s.ok()) << s.status();
  return o.out;
}

TEST(SomkbCli, ImportShowsProgressOnATerminalAndRecordsInTheKb) {
  TempDir dir("import_tty");
  const fs::path cap = SmallCapture(dir.path());
  const fs::path out = dir.path() / "out";
  const fs::path kb = dir.path() / "kb.db";
  const CmdResult r = Somkb({"--kb", kb.string(), "import", cap.string(), "--out", out.string()},
                            /*terminal=*/true);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Terminal progress: redrawn in place ("\r" + clear line), with the stage,
  // frames done/total, elapsed time and an ETA.
  EXPECT_NE(r.out.find("\r\033[K"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("preprocess"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odometry"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3/3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("elapsed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("imported 3 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cx 79.50 cy 59.50 from camera.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 camera perceptions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ATE RMSE"), std::string::npos) << r.out;
  EXPECT_EQ(Lines(out / "trajectory.txt"), 3u);
  EXPECT_TRUE(fs::is_regular_file(out / "cloud.ply"));
  EXPECT_TRUE(fs::is_regular_file(out / "cloud.pcd"));
  EXPECT_GT(fs::file_size(kb), 0u);
}

TEST(SomkbCli, ImportQuietPrintsNothingAndPipesGetPlainLines) {
  TempDir dir("import_quiet");
  const fs::path cap = SmallCapture(dir.path());
  const CmdResult quiet =
      Somkb({"--quiet", "import", cap.string(), "--out", (dir.path() / "q").string()}, true);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.out;
  EXPECT_EQ(quiet.out, "");
  EXPECT_EQ(Lines(dir.path() / "q" / "trajectory.txt"), 3u);
  // Not a terminal (a log file): one plain line per finished stage, no escapes.
  const CmdResult piped = Somkb({"import", cap.string(), "--out", (dir.path() / "p").string()});
  ASSERT_EQ(piped.exit_code, 0) << piped.out;
  EXPECT_EQ(piped.out.find('\033'), std::string::npos) << piped.out;
  EXPECT_EQ(piped.out.find('\r'), std::string::npos) << piped.out;
  EXPECT_NE(piped.out.find("preprocess 3/3 done"), std::string::npos) << piped.out;
  // A failing import says which file and leaves --out empty.
  fs::resize_file(cap / "depth" / fs::directory_iterator(cap / "depth")->path().filename(), 100);
  const CmdResult bad =
      Somkb({"--quiet", "import", cap.string(), "--out", (dir.path() / "b").string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("depth/"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("--skip-bad"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir.path() / "b" / "trajectory.txt"));
}

TEST(SomkbCli, ImportTakesTheOdometryModelAndRejectsAStiffOne) {
  TempDir dir("import_odom");
  const fs::path cap = SmallCapture(dir.path());
  // Not planar (as a handheld tracker's pose guess): height and tilt as horizontal and yaw.
  const CmdResult free = Somkb({"--quiet", "import", cap.string(), "--out",
                                (dir.path() / "f").string(), "--odom-vertical-sigma", "0",
                                "--odom-tilt-sigma-deg", "0", "--odom-drift-per-m", "0.1"});
  ASSERT_EQ(free.exit_code, 0) << free.out;
  EXPECT_EQ(Lines(dir.path() / "f" / "trajectory.txt"), 3u);
  // A zero per-step sigma would make an infinitely stiff edge: refused, naming the flag, nothing
  // written.
  const CmdResult stiff = Somkb({"--quiet", "import", cap.string(), "--out",
                                 (dir.path() / "s").string(), "--odom-sigma", "0"});
  EXPECT_EQ(stiff.exit_code, 2) << stiff.out;
  EXPECT_NE(stiff.out.find("--odom-sigma"), std::string::npos) << stiff.out;
  EXPECT_FALSE(fs::exists(dir.path() / "s" / "trajectory.txt"));
}

// Import with the episodes stage, then one more observation of an episode,
// then the SOM+ paper's query on the map built from perception: a cup put at
// a detected drawer's centre is in it, and the drawer's learnt trajectory is
// found from the cup.
TEST(SomkbCli, ImportRecordsEpisodesAndAnswersThePaperQuery) {
  TempDir dir("import_episodes");
  SimulatorOptions o;
  o.out = (dir.path() / "cap").string();
  o.frames = 2;
  o.kitchen.seed = 3;
  o.interactions = 4;
  ASSERT_TRUE(SimulateCapture(o).ok());
  const fs::path out = dir.path() / "out";
  const fs::path kb = dir.path() / "kb.db";
  const CmdResult r = Somkb({"--kb", kb.string(), "import", o.out, "--out", out.string(),
                             "--stages", "register,episodes"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("episodes 4/4 done"), std::string::npos) << r.out;
  std::ifstream in(out / "import.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"episodes\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"recorded\": 4"), std::string::npos) << json;

  // The first drawer recorded: observing its episode again confirms it.
  const CmdResult drawers = Somkb({"--kb", kb.string(), "query",
                                   "rdfs_individual_of(D, knowrob:'Drawer'), "
                                   "rdf_has(D, knowrob:openingTrajectory, T), "
                                   "current_object_pose(D, P), rdf_has(D, rdfs:label, L)"});
  ASSERT_EQ(drawers.exit_code, 0) << drawers.out;
  ASSERT_NE(drawers.out.find("D = "), std::string::npos) << drawers.out;
  const CmdResult again =
      Somkb({"--kb", kb.string(), "query",
             "rdfs_individual_of(D, knowrob:'Drawer'), rdf_has(D, knowrob:openingTrajectory, _), "
             "rdf_has(D, rdfs:label, literal(lang(_, L))), !, write(L), nl"});
  ASSERT_EQ(again.exit_code, 0) << again.out;
  const std::string label = again.out.substr(0, again.out.find('\n'));
  const fs::path episode = fs::path(o.out) / "interactions" / label;
  ASSERT_TRUE(fs::is_directory(episode)) << again.out;
  const CmdResult observed = Somkb({"--kb", kb.string(), "observe-opening", episode.string()});
  ASSERT_EQ(observed.exit_code, 0) << observed.out;
  EXPECT_NE(observed.out.find("confirmed"), std::string::npos) << observed.out;

  // Cup67 at that drawer's centre, then the paper's query verbatim.
  const CmdResult cup = Somkb(
      {"--kb", kb.string(), "query",
       "rdfs_individual_of(D, knowrob:'Drawer'), rdf_has(D, rdfs:label, literal(lang(_, '" + label +
           "'))), current_object_pose(D, [_, _, _, X, _, _, _, Y, _, _, _, Z|_]), "
           "rdf_assert(knowrob:'Cup67', rdf:type, knowrob:'Cup'), "
           "rdf_assert(knowrob:'Cup67', knowrob:depthOfObject, literal(type(xsd:double, '0.08'))), "
           "rdf_assert(knowrob:'Cup67', knowrob:widthOfObject, literal(type(xsd:double, '0.08'))), "
           "rdf_assert(knowrob:'Cup67', knowrob:heightOfObject, literal(type(xsd:double, "
           "'0.08'))), "
           "somkb_now(Now), perceive(knowrob:'Cup67', [1,0,0,X, 0,1,0,Y, 0,0,1,Z, 0,0,0,1], Now), "
           "write(D), nl"});
  ASSERT_EQ(cup.exit_code, 0) << cup.out;
  const std::string drawer = cup.out.substr(0, cup.out.find('\n'));
  const CmdResult paper = Somkb(
      {"--kb", kb.string(), "query",
       "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
       "knowrob:openingTrajectory, Traj), findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), "
       "Points)"});
  ASSERT_EQ(paper.exit_code, 0) << paper.out;
  EXPECT_NE(paper.out.find("B = '" + drawer + "'"), std::string::npos) << drawer << "\n"
                                                                       << paper.out;
  EXPECT_NE(paper.out.find("OpeningTrajectory_"), std::string::npos) << paper.out;
}

// `somkb evaluate` scores the map the import built in the KB (read back as
// queries see it) against the capture's truth, aligned through the camera
// poses the import recorded; its JSON agrees with the truth's counts and the
// import's own, and a capture without groundtruth.txt is refused by name.
TEST(SomkbCli, EvaluateScoresTheMapInTheKbAgainstTheTruth) {
  TempDir dir("evaluate");
  SimulatorOptions o = test_support::SmallSimOptions(dir.path() / "cap", 320, 12, 3, 0);
  ASSERT_TRUE(SimulateCapture(o).ok());
  const fs::path out = dir.path() / "out";
  const fs::path kb = dir.path() / "kb.db";
  const CmdResult imp = Somkb({"--quiet", "--kb", kb.string(), "import", o.out, "--out",
                               out.string(), "--stages", "register,interpret"});
  ASSERT_EQ(imp.exit_code, 0) << imp.out;
  const CmdResult r = Somkb(
      {"--kb", kb.string(), "evaluate", "--truth", o.out + "/truth.json", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::ifstream tin(o.out + "/truth.json");
  const nlohmann::json truth = nlohmann::json::parse(tin);
  int truth_fronts = 0;
  for (const auto& ob : truth.at("objects"))
    truth_fronts += ob.at("class") == "Door" || ob.at("class") == "Drawer";
  // Every recorded camera pose has a true one; views the import could not
  // register may be left out of the alignment.
  EXPECT_GE(j.at("poses_aligned").get<int>(), 6);
  EXPECT_LE(j.at("poses_aligned").get<int>(), 12);
  EXPECT_EQ(j.at("fronts").at("truth").get<int>(), truth_fronts);
  EXPECT_EQ(j.at("handles").at("truth").get<int>(), static_cast<int>(truth.at("handles").size()));
  std::ifstream iin(out / "import.json");
  const nlohmann::json report = nlohmann::json::parse(iin);
  int built_fronts = 0;
  for (const auto& [klass, n] : report.at("interpretation").at("fronts").items())
    built_fronts += n.get<int>();
  EXPECT_EQ(j.at("built").at("fronts").get<int>(), built_fronts) << r.out;
  EXPECT_EQ(j.at("built").at("handles").get<int>(),
            report.at("interpretation").at("handles").get<int>());
  // Matches are counted once: never more than built or true.
  for (const char* what : {"fronts", "handles"}) {
    EXPECT_LE(j.at(what).at("matched").get<int>(), j.at(what).at("truth").get<int>()) << what;
    EXPECT_LE(j.at(what).at("matched").get<int>(), j.at("built").at(what).get<int>()) << what;
  }
  // What the interpretation reaches on this small capture (12 views at
  // 320x240, several unregistered, at the import's poses): some handles
  // within 5 cm of the truth's, each class right where a front matched.
  EXPECT_GE(j.at("handles").at("matched").get<int>(), 1) << r.out;
  EXPECT_LE(j.at("handles").at("position_error_median_m").get<double>(), 0.05) << r.out;
  EXPECT_EQ(j.at("classes").at("right").get<int>(), j.at("classes").at("of").get<int>()) << r.out;
  // Objects on supports and cabinets are read back from the KB as the
  // fronts are: the truth's counts are the file's, the built ones the import's.
  std::map<std::string, std::string> klass;
  std::set<std::string> front_bodies;
  for (const auto& ob : truth.at("objects")) klass[ob.at("id")] = ob.at("class");
  int truth_items = 0;
  for (const auto& ob : truth.at("objects")) {
    const std::string c = ob.at("class");
    const std::string parent = ob.at("parent").is_string() ? klass[ob.at("parent")] : "";
    truth_items += (c == "Cup" || c == "Bottle" || c == "DinnerPlate") &&
                   (parent == "CounterTop" || parent == "KitchenTable");
    if ((c == "Door" || c == "Drawer") && ob.at("parent").is_string())
      front_bodies.insert(ob.at("parent").get<std::string>());
  }
  int built_items = 0;
  for (const auto& [k, n] : report.at("interpretation").at("objects").items())
    built_items += n.get<int>();
  const auto& objects = j.at("objects");
  EXPECT_EQ(objects.at("truth").get<int>(), truth_items) << r.out;
  EXPECT_EQ(objects.at("built").get<int>(), built_items) << r.out;
  EXPECT_LE(objects.at("matched").get<int>(), std::min(truth_items, built_items)) << r.out;
  EXPECT_LE(objects.at("right_class").get<int>(), objects.at("matched").get<int>()) << r.out;
  int by_class_truth = 0;
  for (const auto& [k, c] : objects.at("by_class").items())
    by_class_truth += c.at("truth").get<int>();
  EXPECT_EQ(by_class_truth, truth_items) << r.out;
  const auto& cabinets = j.at("cabinets");
  EXPECT_EQ(cabinets.at("truth").get<int>(), static_cast<int>(front_bodies.size())) << r.out;
  EXPECT_EQ(cabinets.at("built").get<int>(), report.at("interpretation").at("cabinets").get<int>())
      << r.out;
  EXPECT_LE(cabinets.at("matched").get<int>(),
            std::min(cabinets.at("truth").get<int>(), cabinets.at("built").get<int>()))
      << r.out;
  // On this small capture the import finds objects and cabinets where the
  // truth has them (a matched box holds its centre inside the true body).
  EXPECT_GE(objects.at("matched").get<int>(), 1) << r.out;
  EXPECT_LE(objects.at("position_error_median_m").get<double>(), 0.06) << r.out;
  EXPECT_GE(cabinets.at("matched").get<int>(), 1) << r.out;
  EXPECT_LE(cabinets.at("width_error_median_m").get<double>(), 0.05) << r.out;
  // The text form names the figures.
  const CmdResult text = Somkb({"--kb", kb.string(), "evaluate", "--truth", o.out + "/truth.json"});
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("fronts: recall"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("confusion"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("cabinets: "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("objects on supports: recall"), std::string::npos) << text.out;
  // A truth with a bad field is refused by the file and the field's name.
  {
    nlohmann::json broken = truth;
    broken["objects"][1]["pose"]["position"] = "here";
    const fs::path bad_truth = fs::path(o.out) / "broken_truth.json";
    std::ofstream(bad_truth) << broken.dump();
    const CmdResult bad = Somkb({"--kb", kb.string(), "evaluate", "--truth", bad_truth.string()});
    EXPECT_EQ(bad.exit_code, 2) << bad.out;
    EXPECT_NE(bad.out.find("broken_truth.json: field objects[1].pose.position"), std::string::npos)
        << bad.out;
  }
  // Without groundtruth.txt there is no alignment: refused, naming the file.
  fs::remove(fs::path(o.out) / "groundtruth.txt");
  const CmdResult bad = Somkb({"--kb", kb.string(), "evaluate", "--truth", o.out + "/truth.json"});
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("groundtruth.txt"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace somkb::mapping
