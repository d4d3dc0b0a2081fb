// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb articulation` as a user runs it: on the handle trajectories of a
// simulated capture (compared with each episode's truth), and on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mapping/test_util.h"
#include "nlohmann/json.hpp"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;
using somkb::mapping::test_support::TempDir;

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CliRun Somkb(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(SOMKB_CLI_BINARY) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ArticulationCli, LearnsTheJointOfEverySimulatedEpisode) {
  TempDir dir("articulation_cli");
  const fs::path cap = dir.path() / "cap";
  const CliRun sim = Somkb(
      "-q simulate --seed 5 --frames 1 --cabinets 3 --interactions 3 --width 160 "
      "--height 120 --fx 131.25 --fy 131.25 --cx 79.5 --cy 59.5 --out " +
      cap.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  int episodes = 0;
  for (const auto& e : fs::directory_iterator(cap / "interactions")) {
    ++episodes;
    std::ifstream in(e.path() / "episode.json");
    const nlohmann::json truth = nlohmann::json::parse(in);
    const CliRun r =
        Somkb("articulation --format json " + (e.path() / "handle_trajectory.txt").string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json model = nlohmann::json::parse(r.out);
    EXPECT_EQ(model["type"], truth["type"]) << e.path() << "\n" << r.out;
    double dot = 0.0;
    for (int k = 0; k < 3; ++k)
      dot += model["axis"][k].get<double>() * truth["axis"][k].get<double>();
    EXPECT_GT(dot, std::cos(2.0 * 3.14159265358979 / 180.0))
        << r.out;                                                   // within 2 degrees, same sign
    const double tol = truth["type"] == "revolute" ? 0.035 : 0.01;  // 2 degrees or 1 cm
    EXPECT_NEAR(model["upper"].get<double>(), truth["q_opened"].get<double>(), tol) << r.out;
    EXPECT_TRUE(model["evidence"]["rigid"]["fitted"].get<bool>());
  }
  EXPECT_EQ(episodes, 3);

  // The text form names the type and each model's evidence.
  const fs::path any = fs::directory_iterator(cap / "interactions")->path();
  const CliRun text = Somkb("articulation " + (any / "handle_trajectory.txt").string());
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("type "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("bic revolute"), std::string::npos) << text.out;
}

TEST(ArticulationCli, BadInputExitsTwoNamingTheFile) {
  TempDir dir("articulation_cli_bad");
  const CliRun missing = Somkb("articulation " + (dir.path() / "none.txt").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  EXPECT_NE(missing.out.find("none.txt"), std::string::npos) << missing.out;

  const fs::path two = dir.path() / "two.txt";
  std::ofstream(two) << "1.0 0 0 0 0 0 0 1\n1.1 0.1 0 0 0 0 0 1\n";
  const CliRun short_run = Somkb("articulation " + two.string());
  EXPECT_EQ(short_run.exit_code, 2) << short_run.out;
  EXPECT_NE(short_run.out.find("at least 3"), std::string::npos) << short_run.out;
  EXPECT_NE(short_run.out.find("two.txt"), std::string::npos) << short_run.out;
}

}  // namespace
}  // namespace somkb::mapping
