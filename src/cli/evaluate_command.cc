// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb --kb DB evaluate --truth CAPTURE/truth.json [--format text|json]`:
// scores the map built in the KB (read back as queries see it, not from an
// interpretation in memory) against the simulator's truth. The map is
// aligned to the truth through the trajectory: the camera poses the import
// recorded in the KB against CAPTURE/groundtruth.txt, matched by time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "somkb/mapping/evaluate.h"
#include "somkb/mapping/evaluate_objects.h"
#include "somkb/mapping/interpret_kb.h"
#include "somkb/reason/knowledge_base.h"

namespace somkb::cli {
namespace {

struct EvaluateArgs {
  std::string truth;
  std::string format = "text";
  double max_dt = 0.005;
};

// A TUM trajectory (timestamp tx ty tz qx qy qz qw; # comments).
Result<std::vector<std::pair<double, Eigen::Isometry3d>>> ReadTum(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return IOError(path +
                   ": cannot read the true trajectory; evaluate needs the capture's "
                   "groundtruth.txt beside truth.json");
  }
  std::vector<std::pair<double, Eigen::Isometry3d>> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(ss >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) {
      return CorruptionError(path + ":" + std::to_string(lineno) +
                             ": expected 'timestamp tx ty tz qx qy qz qw'");
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    out.emplace_back(t, T);
  }
  return out;
}

double Pct(int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; }

int RunEvaluate(const EvaluateArgs& a, const CliContext& ctx) {
  if (ctx.kb_path.empty())
    return Fail("evaluate: give the KB of the built map: somkb --kb DB evaluate --truth ...");
  if (a.format != "text" && a.format != "json")
    return Fail("evaluate: --format must be text or json (got '" + a.format + "')");
  auto kb = reason::KnowledgeBase::Open(ctx.kb_path);
  if (!kb.ok()) return Fail(ctx.kb_path + ": " + kb.status().message());
  auto map = mapping::ReadSemanticMap(**kb);
  if (!map.ok()) return Fail(ctx.kb_path + ": " + map.status().message());
  auto cams = mapping::ReadCameraTrajectory(**kb);
  if (!cams.ok()) return Fail(ctx.kb_path + ": " + cams.status().message());
  const std::string gt_path =
      (std::filesystem::path(a.truth).parent_path() / "groundtruth.txt").string();
  auto gt = ReadTum(gt_path);
  if (!gt.ok()) return Fail(gt.status().message());
  // Pair each recorded camera pose with the true pose of the same time.
  std::vector<Eigen::Isometry3d> est, tru;
  std::size_t g = 0;
  for (const auto& [t, T] : *cams) {
    while (g + 1 < gt->size() && std::abs((*gt)[g + 1].first - t) <= std::abs((*gt)[g].first - t))
      ++g;
    if (g < gt->size() && std::abs((*gt)[g].first - t) <= a.max_dt) {
      est.push_back(T);
      tru.push_back((*gt)[g].second);
    }
  }
  if (est.size() < 3) {
    return Fail("evaluate: only " + std::to_string(est.size()) + " of the " +
                std::to_string(cams->size()) + " camera poses in " + ctx.kb_path +
                " have a true pose in " + gt_path +
                " at the same time; import this capture into the KB first");
  }
  auto T = mapping::AlignTrajectory(est, tru);
  if (!T.ok()) return Fail("evaluate: " + T.status().message());
  // Views the import could not register keep only a predicted pose (import.h):
  // they are left out of the alignment when far off the others' fit.
  {
    std::vector<double> res;
    for (std::size_t i = 0; i < est.size(); ++i)
      res.push_back((*T * est[i].translation() - tru[i].translation()).norm());
    const double limit = std::max(0.05, 3 * mapping::MedianOf(res));
    std::vector<Eigen::Isometry3d> e2, t2;
    for (std::size_t i = 0; i < est.size(); ++i)
      if (res[i] <= limit) {
        e2.push_back(est[i]);
        t2.push_back(tru[i]);
      }
    if (e2.size() >= 3 && e2.size() < est.size()) {
      T = mapping::AlignTrajectory(e2, t2);
      if (!T.ok()) return Fail("evaluate: " + T.status().message());
      est.swap(e2);
      tru.swap(t2);
    }
  }
  auto s = mapping::EvaluateInterpretation(*map, a.truth, *T);
  if (!s.ok()) return Fail(s.status().message());
  auto objects = mapping::EvaluateObjects(*map, a.truth, *T);
  if (!objects.ok()) return Fail(objects.status().message());
  const mapping::ObjectScore& o = *objects;
  const char* axes[3] = {"width", "height", "depth"};
  int cupboards = 0, supports = static_cast<int>(map->planes.size());
  for (const auto& c : map->cabinets) cupboards += c.size.allFinite();
  const char* names[3] = {"Drawer", "Door", "ApplianceFront"};
  if (a.format == "json") {
    nlohmann::json j;
    j["poses_aligned"] = est.size();
    j["built"] = {{"fronts", s->built_fronts},
                  {"handles", s->built_handles},
                  {"cabinets", cupboards},
                  {"support_planes", supports}};
    j["fronts"] = {{"truth", s->truth_fronts},
                   {"matched", s->matched_fronts},
                   {"recall", Pct(s->matched_fronts, s->truth_fronts) / 100},
                   {"precision", Pct(s->matched_fronts, s->built_fronts) / 100},
                   {"size_error_median_m", mapping::MedianOf(s->front_size_errors)},
                   {"size_error_max_m", mapping::MaxOf(s->front_size_errors)},
                   {"position_error_median_m", mapping::MedianOf(s->front_position_errors)},
                   {"position_error_max_m", mapping::MaxOf(s->front_position_errors)}};
    j["handles"] = {{"truth", s->truth_handles},
                    {"matched", s->matched_handles},
                    {"recall", Pct(s->matched_handles, s->truth_handles) / 100},
                    {"precision", Pct(s->matched_handles, s->built_handles) / 100},
                    {"specular_truth", s->truth_specular},
                    {"specular_matched", s->matched_specular},
                    {"position_error_median_m", mapping::MedianOf(s->handle_position_errors)},
                    {"position_error_max_m", mapping::MaxOf(s->handle_position_errors)}};
    j["classes"] = {{"right", s->class_right},
                    {"of", s->matched_fronts},
                    {"accuracy", Pct(s->class_right, s->matched_fronts) / 100}};
    nlohmann::json conf = nlohmann::json::object();
    for (int t = 0; t < 3; ++t)
      for (int b = 0; b < 3; ++b) conf[names[t]][names[b]] = s->confusion[t][b];
    j["confusion"] = conf;  // [truth class][built class]
    j["cabinets"] = {{"truth", s->truth_cabinets},
                     {"built", cupboards},
                     {"matched", s->matched_cabinets},
                     {"recall", Pct(s->matched_cabinets, s->truth_cabinets) / 100},
                     {"position_error_median_m", mapping::MedianOf(s->cabinet_position_errors)},
                     {"position_error_max_m", mapping::MaxOf(s->cabinet_position_errors)}};
    for (int i = 0; i < 3; ++i) {
      j["cabinets"][std::string(axes[i]) + "_error_median_m"] =
          mapping::MedianOf(s->cabinet_size_errors[i]);
      j["cabinets"][std::string(axes[i]) + "_error_max_m"] =
          mapping::MaxOf(s->cabinet_size_errors[i]);
    }
    nlohmann::json by_class = nlohmann::json::object();
    for (const auto& [klass, c] : o.classes)
      by_class[klass] = {{"truth", c.truth},
                         {"found", c.found},
                         {"right", c.right},
                         {"built", c.built},
                         {"recall", Pct(c.found, c.truth) / 100}};
    j["objects"] = {{"truth", o.truth},
                    {"built", o.built},
                    {"matched", o.matched},
                    {"right_class", o.right},
                    {"recall", Pct(o.matched, o.truth) / 100},
                    {"precision", Pct(o.matched, o.built) / 100},
                    {"class_accuracy", Pct(o.right, o.matched) / 100},
                    {"position_error_median_m", mapping::MedianOf(o.position_errors)},
                    {"position_error_max_m", mapping::MaxOf(o.position_errors)},
                    {"height_error_median_m", mapping::MedianOf(o.height_errors)},
                    {"by_class", by_class}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("map in %s against %s (aligned through %zu camera poses)\n", ctx.kb_path.c_str(),
              a.truth.c_str(), est.size());
  std::printf("built: %d fronts, %d handles, %d cabinets, %d support planes\n", s->built_fronts,
              s->built_handles, cupboards, supports);
  std::printf(
      "fronts: recall %.1f%% (%d/%d), precision %.1f%%; width/height error median %.1f mm max "
      "%.1f mm; position error median %.1f mm max %.1f mm\n",
      Pct(s->matched_fronts, s->truth_fronts), s->matched_fronts, s->truth_fronts,
      Pct(s->matched_fronts, s->built_fronts), 1000 * mapping::MedianOf(s->front_size_errors),
      1000 * mapping::MaxOf(s->front_size_errors),
      1000 * mapping::MedianOf(s->front_position_errors),
      1000 * mapping::MaxOf(s->front_position_errors));
  std::printf(
      "handles: recall %.1f%% (%d/%d), precision %.1f%%; specular recall %.1f%% (%d/%d); "
      "position error median %.1f mm max %.1f mm\n",
      Pct(s->matched_handles, s->truth_handles), s->matched_handles, s->truth_handles,
      Pct(s->matched_handles, s->built_handles), Pct(s->matched_specular, s->truth_specular),
      s->matched_specular, s->truth_specular, 1000 * mapping::MedianOf(s->handle_position_errors),
      1000 * mapping::MaxOf(s->handle_position_errors));
  std::printf("classes: %.1f%% right (%d/%d); confusion [truth][built] (Drawer Door Appliance):",
              Pct(s->class_right, s->matched_fronts), s->class_right, s->matched_fronts);
  for (int t = 0; t < 3; ++t)
    std::printf(" [%d %d %d]", s->confusion[t][0], s->confusion[t][1], s->confusion[t][2]);
  std::printf("\n");
  std::printf("cabinets: %d/%d matched (%d built); position error median %.1f mm max %.1f mm",
              s->matched_cabinets, s->truth_cabinets, cupboards,
              1000 * mapping::MedianOf(s->cabinet_position_errors),
              1000 * mapping::MaxOf(s->cabinet_position_errors));
  for (int i = 0; i < 3; ++i)
    std::printf("; %s error median %.1f mm max %.1f mm", axes[i],
                1000 * mapping::MedianOf(s->cabinet_size_errors[i]),
                1000 * mapping::MaxOf(s->cabinet_size_errors[i]));
  std::printf("\n");
  std::printf(
      "objects on supports: recall %.1f%% (%d/%d), right class %.1f%% (%d/%d), precision "
      "%.1f%% (%d built); position error median %.1f mm max %.1f mm\n",
      Pct(o.matched, o.truth), o.matched, o.truth, Pct(o.right, o.matched), o.right, o.matched,
      Pct(o.matched, o.built), o.built, 1000 * mapping::MedianOf(o.position_errors),
      1000 * mapping::MaxOf(o.position_errors));
  for (const auto& [klass, c] : o.classes)
    std::printf("  %s: truth %d found %d right class %d built %d\n", klass.c_str(), c.truth,
                c.found, c.right, c.built);
  return 0;
}

}  // namespace

void RegisterEvaluateCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Score the map built in --kb against a simulated capture's truth.json");
  cmd->add_option("--truth", args->truth, "CAPTURE/truth.json (groundtruth.txt beside it)")
      ->required();
  cmd->add_option("--format", args->format, "text or json")->capture_default_str();
  cmd->add_option("--max-dt", args->max_dt,
                  "A camera pose pairs with a true pose at most this far in time (s)")
      ->capture_default_str();
  cmd->callback([args, &ctx]() { ctx.run = [args, &ctx]() { return RunEvaluate(*args, ctx); }; });
}

}  // namespace somkb::cli
