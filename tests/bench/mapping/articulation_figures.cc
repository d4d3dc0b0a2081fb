// SPDX-License-Identifier: BSD-3-Clause
//
// Articulation figures (issue 17): over simulator seeds and every opening
// episode, the joint type accuracy, the axis, hinge and opened-range errors
// against episode.json, the front's width/height errors against truth.json,
// the time to learn one 50-point trajectory and the time per episode.
//
// Usage: articulation_figures [--seeds N] [--first-seed S] [--interactions K] [--out DIR]
//                             [--reuse] [--smoke]
//   --seeds N, --first-seed S  simulator seeds S .. S+N-1 (default 1..5)
//   --out DIR keeps the simulated captures there (default: a temporary folder)
//   --reuse   with --out, a seed's capture already there is measured again, not re-simulated
//   --smoke   one seed, two episodes of a 3-cabinet kitchen (the ctest smoke run)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"
#include "somkb/mapping/articulation.h"
#include "somkb/mapping/episode.h"
#include "somkb/sim/simulator.h"

namespace {
namespace fs = std::filesystem;
using Eigen::Vector3d;
using namespace somkb::mapping;
namespace sim = somkb::sim;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Vector3d Vec(const nlohmann::json& j) { return Vector3d(j[0], j[1], j[2]); }

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// A 50-sample door trajectory with the simulator's noise, for timing.
std::vector<TrajectorySample> Door50() {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<TrajectorySample> out;
  const Vector3d hinge(1.8, 0.58, 0.7);
  for (int i = 0; i < 50; ++i) {
    const double tau = i / 49.0;
    const double q = 1.41 * tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(q, -Vector3d::UnitZ()).toRotationMatrix();
    TrajectorySample s;
    s.timestamp = 0.1 * i;
    s.position = hinge + r * Vector3d(-0.45, 0.03, 0.0) + 0.005 * Vector3d(g(rng), g(rng), g(rng));
    s.orientation = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.5 * kDeg * g(rng), Vector3d(g(rng), g(rng), g(rng)).normalized()) * r);
    out.push_back(s);
  }
  return out;
}

struct Row {
  std::string id, type_truth, type_learnt;
  double axis_deg = 0, hinge_m = std::nan(""), range_err = 0, width_err = std::nan(""),
         height_err = std::nan(""), seconds = 0, register_seconds = 0, read_seconds = 0,
         cpu_seconds = 0;
  bool ok = false;
  bool complete = false;
  std::string error;
};

}  // namespace

int main(int argc, char** argv) {
  int seeds = 5, interactions = 6, first_seed = 1;
  bool smoke = false, reuse = false;
  EpisodeOptions episode_options;
  std::string out_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc)
      seeds = std::max(1, std::atoi(argv[++i]));
    else if (a == "--interactions" && i + 1 < argc)
      interactions = std::max(1, std::atoi(argv[++i]));
    else if (a == "--out" && i + 1 < argc)
      out_dir = argv[++i];
    else if (a == "--first-seed" && i + 1 < argc)
      first_seed = std::max(1, std::atoi(argv[++i]));
    else if (a == "--reuse")
      reuse = true;
    else if (a == "--smoke")
      smoke = true;
    else {
      std::fprintf(
          stderr,
          "usage: articulation_figures [--seeds N] [--first-seed S] [--interactions K] [--out DIR] "
          "[--reuse] [--smoke]\n");
      return 2;
    }
  }
  if (smoke) seeds = 1, interactions = 2;
  const bool temp = out_dir.empty();
  if (temp)
    out_dir =
        (fs::temp_directory_path() / ("somkb_articulation_figures_" + std::to_string(::getpid())))
            .string();

  // Learning time of one 50-point trajectory, median of many runs: wall
  // time, and the thread's CPU time (what the learner costs, whatever the
  // machine's load).
  const std::vector<TrajectorySample> door = Door50();
  std::vector<double> learn_ms, learn_cpu_ms;
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
  };
  for (int i = 0; i < (smoke ? 5 : 1000); ++i) {
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    auto m = LearnArticulation(door);
    learn_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    learn_cpu_ms.push_back(cpu_now() - c0);
    if (!m.ok() || m->type != JointModelType::kRevolute) {
      std::fprintf(stderr, "articulation_figures: the timing door was not learnt as revolute\n");
      return 1;
    }
  }

  std::vector<Row> rows;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
    sim::SimulatorOptions sim;
    sim.out = (fs::path(out_dir) / ("seed" + std::to_string(seed))).string();
    sim.kitchen.seed = static_cast<std::uint64_t>(seed);
    sim.frames = 1;  // only the episodes are measured
    sim.interactions = interactions;
    sim.overwrite = true;
    // The smoke run keeps the full image: at 320x240 no moved point is
    // confirmed yet (a known limit of the image-space difference).
    if (smoke) sim.kitchen.cabinets = 3;
    std::vector<std::string> ids;
    if (reuse && fs::exists(fs::path(sim.out) / "truth.json")) {
      // An earlier run's capture of this seed (same --interactions assumed).
      for (const auto& e : fs::directory_iterator(fs::path(sim.out) / "interactions"))
        if (e.is_directory()) ids.push_back(e.path().filename().string());
      std::sort(ids.begin(), ids.end());
    } else {
      auto summary = sim::SimulateCapture(sim);
      if (!summary.ok()) {
        std::fprintf(stderr, "articulation_figures: seed %d: %s\n", seed,
                     summary.status().message().c_str());
        return 2;
      }
      ids = summary->interaction_ids;
    }
    std::ifstream truth_in(fs::path(sim.out) / "truth.json");
    const nlohmann::json truth = nlohmann::json::parse(truth_in);
    for (const std::string& id : ids) {
      const fs::path ep_dir = fs::path(sim.out) / "interactions" / id;
      std::ifstream in(ep_dir / "episode.json");
      const nlohmann::json ep = nlohmann::json::parse(in);
      Row row;
      row.id = "seed" + std::to_string(seed) + "/" + id;
      row.type_truth = ep["type"];
      auto r = ProcessEpisode(ep_dir.string(), episode_options);
      if (!r.ok()) {
        row.error = r.status().message();
        rows.push_back(row);
        continue;
      }
      row.ok = true;
      row.seconds = r->seconds;
      row.register_seconds = r->register_seconds;
      row.read_seconds = r->read_seconds;
      row.cpu_seconds = r->cpu_seconds;
      row.complete = r->front.complete;
      const ArticulationModel& m = r->joint;
      row.type_learnt = JointModelTypeName(m.type);
      const Vector3d axis = Vec(ep["axis"]).normalized();
      row.axis_deg = std::acos(std::clamp(m.axis.dot(axis), -1.0, 1.0)) / kDeg;
      row.range_err = (m.upper - m.lower) - ep["q_opened"].get<double>();
      if (m.type == JointModelType::kRevolute) {
        const Vector3d v = m.origin - Vec(ep["origin"]);
        row.hinge_m = (v - v.dot(axis) * axis).norm();
        row.range_err /= kDeg;  // degrees
      } else {
        row.range_err *= 1000.0;  // mm
      }
      for (const auto& o : truth["objects"]) {
        if (o["id"] != ep["object"]) continue;
        const auto& q = o["pose"]["orientation"];
        const Eigen::Matrix3d R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
        const Vector3d dims = Vec(o["dimensions"]);
        int n_axis = 0;
        for (int k = 1; k < 3; ++k)
          if (std::fabs(R.col(k).dot(r->front.normal)) >
              std::fabs(R.col(n_axis).dot(r->front.normal)))
            n_axis = k;
        for (int k = 0; k < 3; ++k) {
          if (k == n_axis) continue;
          if (std::fabs(R.col(k).dot(r->front.height_axis)) > 0.7)
            row.height_err = 1000.0 * (r->front.height_m - dims(k));
          else
            row.width_err = 1000.0 * (r->front.width_m - dims(k));
        }
      }
      rows.push_back(row);
    }
  }
  if (temp) fs::remove_all(out_dir);

  std::printf("%-22s %-9s %-9s %8s %8s %9s %9s %9s %7s %6s %6s %6s\n", "episode", "truth", "learnt",
              "axis_deg", "hinge_mm", "range_err", "width_mm", "height_mm", "time_s", "read", "reg",
              "cpu_s");
  int right = 0, ok = 0, cut = 0;
  std::vector<double> axis, hinge, range_m, range_deg, width, height, secs, reg_secs, cpu_secs;
  for (const Row& r : rows) {
    if (!r.ok) {
      std::printf("%-22s %-9s FAILED: %s\n", r.id.c_str(), r.type_truth.c_str(), r.error.c_str());
      continue;
    }
    ++ok;
    right += r.type_learnt == r.type_truth;
    std::printf("%-22s %-9s %-9s %8.2f %8.1f %9.2f %9.1f %9.1f %7.2f %6.2f %6.2f %6.2f%s\n",
                r.id.c_str(), r.type_truth.c_str(), r.type_learnt.c_str(), r.axis_deg,
                1000.0 * r.hinge_m, r.range_err, r.width_err, r.height_err, r.seconds,
                r.read_seconds, r.register_seconds, r.cpu_seconds, r.complete ? "" : " cut");
    axis.push_back(r.axis_deg);
    if (std::isfinite(r.hinge_m)) hinge.push_back(1000.0 * r.hinge_m);
    (r.type_learnt == "revolute" ? range_deg : range_m).push_back(std::fabs(r.range_err));
    if (r.complete && std::isfinite(r.width_err)) width.push_back(std::fabs(r.width_err));
    if (r.complete && std::isfinite(r.height_err)) height.push_back(std::fabs(r.height_err));
    cut += !r.complete;
    secs.push_back(r.seconds);
    reg_secs.push_back(r.register_seconds);
    cpu_secs.push_back(r.cpu_seconds);
  }
  std::printf("\nepisodes %zu (processed %d), joint type right %d (%.1f%%)\n", rows.size(), ok,
              right, rows.empty() ? 0.0 : 100.0 * right / static_cast<double>(rows.size()));
  std::printf("axis error deg: median %.2f, 95th %.2f (goal <= 0.5, <= 2)\n", Quantile(axis, 0.5),
              Quantile(axis, 0.95));
  std::printf("hinge position error mm: median %.1f, max %.1f (goal <= 10)\n", Quantile(hinge, 0.5),
              Quantile(hinge, 1.0));
  std::printf(
      "opened range |error|: prismatic median %.1f mm max %.1f mm (goal <= 10); revolute "
      "median %.2f deg max %.2f deg (goal <= 2)\n",
      Quantile(range_m, 0.5), Quantile(range_m, 1.0), Quantile(range_deg, 0.5),
      Quantile(range_deg, 1.0));
  std::printf(
      "front |error| mm over %zu whole fronts (%d cut by the image border): width median %.1f "
      "(95th %.1f, max %.1f), height median %.1f (95th %.1f, max %.1f) (goal median <= 5)\n",
      width.size(), cut, Quantile(width, 0.5), Quantile(width, 0.95), Quantile(width, 1.0),
      Quantile(height, 0.5), Quantile(height, 0.95), Quantile(height, 1.0));
  std::printf(
      "learn one 50-point trajectory: CPU median %.3f ms (95th %.3f), wall median %.3f ms (95th "
      "%.3f) over %zu runs (goal <= 1 ms)\n",
      Quantile(learn_cpu_ms, 0.5), Quantile(learn_cpu_ms, 0.95), Quantile(learn_ms, 0.5),
      Quantile(learn_ms, 0.95), learn_ms.size());
  std::printf(
      "one episode (read, register, difference, front, learn): median %.2f s, max %.2f s "
      "(goal <= 2 s); of it registration median %.2f s, max %.2f s; CPU (both threads) median "
      "%.2f s, max %.2f s\n",
      Quantile(secs, 0.5), Quantile(secs, 1.0), Quantile(reg_secs, 0.5), Quantile(reg_secs, 1.0),
      Quantile(cpu_secs, 0.5), Quantile(cpu_secs, 1.0));
  return ok == static_cast<int>(rows.size()) ? 0 : 1;
}
