// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb --kb FILE.db import CAPTURE [--out DIR]`: batch import of an RGB-D
// capture (TUM folder, simulator folder, or folder of PCD files): merged
// cloud (PLY, PCD) and trajectory (TUM) into --out, and the capture, its
// parameters, each view's camera pose as a timed perception and the
// registration quality into the KB.
// `somkb import --socket S CAPTURE [--out DIR] [--name N]` asks a running
// server to do the same into the KB it serves; the server runs ImportInto(),
// the very code of the local command (MakeServerImporter).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "somkb/mapping/episode_kb.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/import_kb.h"
#include "somkb/mapping/interpret_kb.h"
#include "somkb/mapping/mesh_kb.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/som/vocabulary.h"

namespace somkb::cli {
namespace {

struct ImportArgs {
  std::string socket;  // non-empty: ask the server on this socket to import
  std::string capture;
  std::string out;
  std::string tum_camera = "fr1";
  std::string name;
  bool no_loops = false;
  bool no_pose_guess = false;
  std::string stages = "register,interpret,episodes";
  mapping::ImportOptions options;
};

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof(buf), "%.0fs", s);
  else
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

mapping::ImportOptions OptionsOf(const ImportArgs& a) {
  mapping::ImportOptions opt = a.options;
  opt.out_dir = a.out;
  opt.loop_closure = !a.no_loops;
  opt.use_pose_guess = !a.no_pose_guess;
  opt.interpret = a.stages == "all" || a.stages.find("interpret") != std::string::npos;
  opt.mesh = a.stages == "all" || a.stages.find("mesh") != std::string::npos;
  return opt;
}

struct ImportOutcome {
  mapping::ImportReport report;
  bool recorded = false;                           // a KB was given and the import recorded in it
  mapping::ImportRecord record;                    // what was recorded
  bool map_recorded = false;                       // the interpreted map was asserted too
  mapping::MapRecord map;                          // what it asserted
  std::vector<mapping::EpisodeOutcome> episodes;   // CAPTURE/interactions, when that stage runs
  bool mesh_recorded = false;                      // the map's mesh was recorded too
  std::vector<mapping::ObjectMesh> object_meshes;  // fronts' and cabinets' own meshes
};

// Adds what the KB received to the import's import.json (written before the
// KB was touched), so the folder says how many objects were asserted.
Status NoteMapInImportJson(const mapping::ImportReport& report, const mapping::MapRecord& map) {
  for (const auto& f : report.written) {
    if (std::filesystem::path(f).filename() != "import.json") continue;
    nlohmann::json j;
    {
      std::ifstream in(f);
      j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    }
    if (j.is_discarded())
      return CorruptionError(f + ": not JSON after the import wrote it; re-run the import");
    j["kb_map"] = {{"map", map.map_iri},
                   {"objects", map.objects()},
                   {"new", map.created},
                   {"perceived_again", map.reperceived},
                   {"joints", map.joints.size()}};
    std::ofstream out(f, std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) return IOError(f + ": could not rewrite it with the KB's map objects");
  }
  return Status::Ok();
}

bool RunsEpisodes(const std::string& stages) {
  return stages == "all" || stages.find("episodes") != std::string::npos;
}

// Adds the episode counts to OUT/import.json (written by the import itself).
Status AddEpisodeCounts(const std::string& out_dir, const std::vector<mapping::EpisodeOutcome>& e) {
  if (out_dir.empty()) return Status::Ok();
  const std::filesystem::path path = std::filesystem::path(out_dir) / "import.json";
  nlohmann::json j = nlohmann::json::object();
  if (std::ifstream in(path); in) {
    j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded())
      return CorruptionError(path.string() + ": not JSON; re-run the import to rewrite it");
  }
  std::size_t recorded = 0, reused = 0, failed = 0;
  for (const auto& o : e) {
    recorded += o.record.has_value();
    reused += o.record && o.record->reused;
    failed += !o.status.ok();
  }
  j["episodes"] = {{"processed", e.size() - failed},
                   {"recorded", recorded},
                   {"reused", reused},
                   {"failed", failed}};
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) return IOError(path.string() + ": cannot write the episode counts");
  return Status::Ok();
}

// The import shared by `somkb import` and the server's import op: runs the
// pipeline, then records it through the KB's API (when kb is given).
Result<ImportOutcome> ImportInto(reason::KnowledgeBase* kb,
                                 const ImportArgs& a,
                                 std::function<void(const mapping::ImportProgress&)> progress) {
  SOMKB_ASSIGN_OR_RETURN(auto camera, mapping::ParseTumCamera(a.tum_camera));
  mapping::ImportOptions opt = OptionsOf(a);
  opt.capture.tum_camera = camera;
  opt.progress = std::move(progress);
  ImportOutcome out;
  SOMKB_ASSIGN_OR_RETURN(out.report, mapping::ImportCapture(a.capture, opt));
  if (kb != nullptr) {
    auto rec = mapping::RecordImport(*kb, out.report, opt, a.name);
    if (!rec.ok()) return rec.status().WithContext("recording the import in the KB");
    out.record = std::move(rec).value();
    out.recorded = true;
    if (out.report.map && !out.report.frames.empty()) {
      // The map's objects are perceived when the capture ended.
      mapping::RecordMapOptions mo;
      mo.view_evidence = out.record.perceptions;
      mo.capture = out.record.capture_iri;
      mo.name = std::string(som::vocab::LocalName(out.record.map_iri))
                    .substr(std::string_view("SemanticEnvironmentMap_").size());
      auto map = mapping::RecordSemanticMap(*kb, *out.report.map, out.record.map_iri,
                                            out.report.frames.back().timestamp, mo);
      if (!map.ok()) return map.status().WithContext("asserting the interpreted map in the KB");
      out.map = std::move(map).value();
      out.map_recorded = true;
      SOMKB_RETURN_IF_ERROR(NoteMapInImportJson(out.report, out.map));
    }
    if (out.report.mesh) {
      // Each interpreted front and cabinet gets its own mesh cut from the map's.
      if (out.map_recorded && !a.out.empty()) {
        auto objects =
            mapping::WriteObjectMeshes(*out.report.map, out.map, out.report.mesh->mesh,
                                       (std::filesystem::path(a.out) / "objects").string());
        if (!objects.ok()) return objects.status().WithContext("writing the objects' meshes");
        out.object_meshes = std::move(objects).value();
      }
      auto st = mapping::RecordMapMesh(*kb, out.record.map_iri, out.record.capture_iri,
                                       *out.report.mesh, out.object_meshes);
      if (!st.ok()) return st.WithContext("recording the map's mesh in the KB");
      out.mesh_recorded = true;
    }
  }
  const std::string interactions = (std::filesystem::path(a.capture) / "interactions").string();
  if (RunsEpisodes(a.stages) && std::filesystem::is_directory(interactions)) {
    mapping::EpisodeRecordOptions eo;
    eo.map_iri = out.record.map_iri;
    const auto t0 = std::chrono::steady_clock::now();
    SOMKB_ASSIGN_OR_RETURN(
        out.episodes,
        mapping::ProcessEpisodes(kb, interactions, eo, [&](std::size_t done, std::size_t total) {
          if (opt.progress) {
            mapping::ImportProgress p;
            p.stage = "episodes";
            p.done = done;
            p.total = total;
            p.elapsed_s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            opt.progress(p);
          }
        }));
    SOMKB_RETURN_IF_ERROR(AddEpisodeCounts(a.out, out.episodes));
  }
  return out;
}

int RunRemoteImport(const ImportArgs& a, const CliContext& ctx) {
  if (!ctx.kb_path.empty())
    return Fail(
        "import: give either --kb (import here) or --socket (the server imports), not both");
  std::error_code ec;
  auto abs = [&](const std::string& p) {
    if (p.empty()) return p;
    auto x = std::filesystem::absolute(p, ec);
    return ec ? p : x.string();
  };
  auto client = server::Client::Connect(a.socket);
  if (!client.ok()) return Fail(client.status().message());
  nlohmann::json req = {{"op", "import"}, {"capture", abs(a.capture)}};
  if (!a.out.empty()) req["out"] = abs(a.out);
  if (!a.name.empty()) req["name"] = a.name;
  auto reply = (*client)->Call(req);
  if (!reply.ok()) return Fail(reply.status().message());
  if (!ctx.quiet) {
    std::printf("server imported %s: recorded %s with %s camera perceptions\n", a.capture.c_str(),
                (*reply).value("capture", std::string("?")).c_str(),
                (*reply)["count"].dump().c_str());
  }
  return 0;
}

int RunImport(ImportArgs& a, const CliContext& ctx) {
  if (a.stages != "all") {
    std::size_t from = 0;
    bool has_register = false;
    while (from <= a.stages.size()) {
      const std::size_t comma = std::min(a.stages.find(',', from), a.stages.size());
      const std::string stage = a.stages.substr(from, comma - from);
      if (stage != "register" && stage != "interpret" && stage != "episodes" && stage != "mesh")
        return Fail("import: --stages " + a.stages + ": unknown stage '" + stage +
                    "'; use a comma list of register, interpret, episodes, mesh "
                    "(default register,interpret,episodes) or all");
      has_register = has_register || stage == "register";
      from = comma + 1;
    }
    if (!has_register) return Fail("import: --stages " + a.stages + ": must include register");
  }
  if ((a.stages == "all" || a.stages.find("mesh") != std::string::npos) && a.out.empty() &&
      a.socket.empty())
    return Fail("import: the mesh stage writes mesh.glb, mesh.obj and mesh.ply; give --out DIR");
  if (!a.socket.empty()) return RunRemoteImport(a, ctx);
  if (auto camera = mapping::ParseTumCamera(a.tum_camera); !camera.ok())
    return Fail(camera.status().message());
  // Open the KB first: a bad --kb fails before minutes of work. Opened as
  // every command opens a KB (T-box, rules), and recorded through its API.
  std::unique_ptr<reason::KnowledgeBase> kb;
  if (!ctx.kb_path.empty()) {
    auto opened = reason::KnowledgeBase::Open(ctx.kb_path);
    if (!opened.ok()) return Fail(ctx.kb_path + ": " + opened.status().message());
    kb = std::move(*opened);
  }
  const bool tty = isatty(fileno(stderr)) != 0;
  std::string last_stage;
  std::function<void(const mapping::ImportProgress&)> progress;
  if (!ctx.quiet) {
    progress = [&](const mapping::ImportProgress& p) {
      const double frac =
          p.total ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
      const double eta = frac > 0 ? p.elapsed_s * (1 - frac) / frac : 0;
      if (tty) {
        std::fprintf(stderr, "\r\033[K%-10s %zu/%zu  elapsed %s  stage ETA %s", p.stage.c_str(),
                     p.done, p.total, FormatDuration(p.elapsed_s).c_str(),
                     FormatDuration(eta).c_str());
        if (p.done == p.total) std::fprintf(stderr, "\n");
      } else if (p.done == p.total && p.stage != last_stage) {
        std::fprintf(stderr, "%s %zu/%zu done, elapsed %s\n", p.stage.c_str(), p.done, p.total,
                     FormatDuration(p.elapsed_s).c_str());
      }
      if (p.done == p.total) last_stage = p.stage;
    };
  }
  auto outcome = ImportInto(kb.get(), a, progress);
  if (!outcome.ok()) return Fail(outcome.status().message());
  const mapping::ImportReport* report = &outcome->report;
  std::string kb_note = "no --kb given: nothing recorded in a knowledge base";
  if (outcome->recorded) {
    kb_note = "recorded " + outcome->record.capture_iri + " with " +
              std::to_string(outcome->record.perceptions.size()) + " camera perceptions in " +
              ctx.kb_path;
    if (outcome->map_recorded) {
      kb_note += "\nasserted " + std::to_string(outcome->map.objects()) + " map objects in " +
                 outcome->map.map_iri + " (" + std::to_string(outcome->map.created) + " new, " +
                 std::to_string(outcome->map.reperceived) + " perceived again, " +
                 std::to_string(outcome->map.joints.size()) + " joint hypotheses)";
    }
  }
  if (!ctx.quiet) {
    std::size_t accepted = 0;
    for (const auto& p : report->pairs) accepted += p.accepted;
    std::printf(
        "imported %zu views (%s capture) in %.1f s: %zu/%zu pairs registered, %zu merged points\n",
        report->poses.size(), mapping::CaptureKindName(report->kind), report->seconds, accepted,
        report->pairs.size(), report->merged_points);
    std::printf("camera: fx %.2f fy %.2f cx %.2f cy %.2f from %s\n", report->intrinsics.fx,
                report->intrinsics.fy, report->intrinsics.cx, report->intrinsics.cy,
                report->intrinsics_source.c_str());
    if (report->ate_rmse >= 0) {
      std::printf("ATE RMSE against groundtruth.txt: %.1f mm", report->ate_rmse * 1000);
      if (report->guess_ate_rmse >= 0)
        std::printf(" (pose guess: %.1f mm)", report->guess_ate_rmse * 1000);
      std::printf("\n");
    }
    if (report->map) {
      const auto& m = *report->map;
      int specular = 0;
      for (const auto& h : m.handles) specular += h.specular;
      std::printf(
          "interpreted in %.1f s: %zu planes (floor %s), %zu fronts, %zu handles (%d specular), "
          "%zu "
          "cabinets, %zu objects on supports\n",
          m.seconds, m.planes.size(), m.floor_found ? "found" : "not found", m.fronts.size(),
          m.handles.size(), specular, m.cabinets.size(), m.objects.size());
    }
    if (report->mesh) {
      const auto& m = *report->mesh;
      std::printf(
          "meshed in %.1f s: %zu triangles (Poisson %zu; trimmed %zu far from the points, %zu "
          "seen through), %s\n",
          m.seconds, m.mesh.mesh.faces.size(), m.surface.poisson_triangles,
          m.surface.density_trimmed, m.surface.carved,
          m.textured ? ("atlas " + std::to_string(m.mesh.atlas_width) + "x" +
                        std::to_string(m.mesh.atlas_height) + ", fill " +
                        std::to_string(static_cast<int>(m.texture.fill * 100)) + "%")
                           .c_str()
                     : "vertex colours (no colour views)");
      std::printf("mesh: %s%s\n", m.files.glb.c_str(),
                  outcome->mesh_recorded ? " (the map's knowrob:pathToCadModel)" : "");
      if (!outcome->object_meshes.empty())
        std::printf("object meshes: %zu fronts and cabinets in %s/objects\n",
                    outcome->object_meshes.size(), a.out.c_str());
    }
    for (const auto& e : outcome->episodes) {
      if (!e.status.ok())
        std::printf("episode %s: not recorded: %s\n", e.dir.c_str(), e.status.message().c_str());
      else if (e.record)
        std::printf("episode %s: %s %s %s\n", e.dir.c_str(),
                    mapping::JointModelTypeName(e.result->joint.type),
                    mapping::EpisodeRecordVerb(*e.record).c_str(), e.record->part_iri.c_str());
      else
        std::printf("episode %s: %s (no --kb: not recorded)\n", e.dir.c_str(),
                    mapping::JointModelTypeName(e.result->joint.type));
    }
    for (const auto& s : report->skipped) std::printf("skipped: %s\n", s.c_str());
    for (std::size_t v : report->unregistered) {
      std::printf(
          "unregistered: view %zu (%s): no step or loop registered it to the map; left out "
          "of the cloud and the map\n",
          v + 1, report->frames[v].depth_path.c_str());
    }
    for (const auto& g : report->detached_groups) {
      std::string list;
      for (std::size_t v : g) list += (list.empty() ? "" : " ") + std::to_string(v + 1);
      std::printf(
          "detached: views %s registered to each other but to no view of the map (a larger "
          "group anchors it); try a smaller --stride or more overlap between them\n",
          list.c_str());
    }
    for (const auto& d : report->pose_graph.dropped) {
      std::printf("dropped loop %zu-%zu (%s): off by %.0f mm, %.1f deg\n", d.i + 1, d.j + 1,
                  d.reason, d.translation_error * 1000, d.rotation_error_deg);
    }
    for (const auto& f : report->written) std::printf("wrote %s\n", f.c_str());
    std::printf("%s\n", kb_note.c_str());
  }
  return 0;
}

}  // namespace

server::KbBackend::Importer MakeServerImporter() {
  return
      [](reason::KnowledgeBase& kb, const server::ImportRequest& r) -> Result<server::WriteResult> {
        ImportArgs a;
        a.capture = r.capture;
        a.out = r.out;
        a.name = r.name;
        SOMKB_ASSIGN_OR_RETURN(ImportOutcome outcome, ImportInto(&kb, a, nullptr));
        const mapping::ImportRecord& rec = outcome.record;
        return server::WriteResult{rec.perceptions.size(),
                                   nlohmann::json{{"capture", rec.capture_iri},
                                                  {"camera", rec.camera_iri},
                                                  {"map", rec.map_iri},
                                                  {"views", outcome.report.frames.size()},
                                                  {"map_objects", outcome.map.objects()},
                                                  {"map_objects_new", outcome.map.created}}};
      };
}

void RegisterImportCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<ImportArgs>();
  auto& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Import an RGB-D capture (TUM or simulator folder, or a folder of .pcd files) into a map");
  cmd->add_option("capture", args->capture, "Capture folder")->required();
  cmd->add_option("--socket", args->socket,
                  "Ask the server on this socket to import into the KB it serves (with --out "
                  "and --name; the other knobs keep their defaults there)");
  cmd->add_option("--out", args->out,
                  "Folder for cloud.ply, cloud.pcd, trajectory.txt, import.json");
  cmd->add_option("--name", args->name, "Name used in the KB IRIs (default: the folder's name)");
  cmd->add_flag("--skip-bad", o.skip_bad,
                "Skip views whose files are missing or corrupt (and report them)");
  cmd->add_option("--tum-camera", args->tum_camera,
                  "Intrinsics when the folder has no camera file: fr1, fr2, fr3, ros")
      ->capture_default_str();
  cmd->add_option("--max-frames", o.capture.max_frames, "Import only the first N views (0 = all)")
      ->capture_default_str();
  cmd->add_option("--stride", o.capture.frame_stride, "Take every k-th view")
      ->capture_default_str();
  cmd->add_option("--min-depth", o.preprocess.min_depth, "Drop depth closer than this (m)")
      ->capture_default_str();
  cmd->add_option("--max-depth", o.preprocess.max_depth, "Drop depth farther than this (m)")
      ->capture_default_str();
  cmd->add_option("--voxel", o.preprocess.voxel_size, "Voxel size of each view's fine cloud (m)")
      ->capture_default_str();
  cmd->add_option("--merge-voxel", o.merge_voxel, "Voxel size of the merged cloud (m)")
      ->capture_default_str();
  cmd->add_option("--outlier-k", o.preprocess.outlier_neighbours,
                  "Statistical outlier removal: neighbours (0 = off)")
      ->capture_default_str();
  cmd->add_option("--outlier-stddev", o.preprocess.outlier_stddev,
                  "Statistical outlier removal: threshold (sigma)")
      ->capture_default_str();
  cmd->add_option("--normal-k", o.preprocess.normal_neighbours,
                  "Neighbours for normals of unorganised clouds")
      ->capture_default_str();
  cmd->add_option("--mls-radius", o.preprocess.mls_radius,
                  "Moving Least Squares radius (m, 0 = off)")
      ->capture_default_str();
  cmd->add_option("--icp-levels", o.preprocess.icp_levels, "ICP voxel sizes, coarse to fine (m)")
      ->capture_default_str();
  cmd->add_option("--icp-iterations", o.icp.max_iterations, "ICP iterations per level")
      ->capture_default_str();
  cmd->add_option("--min-fitness", o.min_pair_fitness,
                  "Pairs with a lower inlier fraction are not trusted")
      ->capture_default_str();
  cmd->add_option("--max-rmse", o.max_pair_rmse,
                  "Pairs with a larger inlier RMSE (m) are not trusted")
      ->capture_default_str();
  cmd->add_option("--loop-overlap", o.min_loop_overlap,
                  "Frustum overlap to try a non-neighbouring pair")
      ->capture_default_str();
  cmd->add_option("--loops-per-view", o.max_loops_per_view, "Earlier views tried per view")
      ->capture_default_str();
  cmd->add_option("--odom-sigma", o.odom_sigma, "Pose-guess noise per step, horizontal (m)")
      ->capture_default_str();
  cmd->add_option("--odom-sigma-deg", o.odom_sigma_deg, "Pose-guess noise per step, yaw (degrees)")
      ->capture_default_str();
  cmd->add_option("--odom-drift-per-m", o.odom_drift_per_m,
                  "Pose-guess drift per metre travelled (m)")
      ->capture_default_str();
  cmd->add_option("--odom-drift-deg-per-m", o.odom_drift_deg_per_m,
                  "Pose-guess yaw drift per metre travelled (degrees)")
      ->capture_default_str();
  cmd->add_option("--odom-vertical-sigma", o.odom_vertical_sigma,
                  "Pose-guess height noise (m); 0 = as horizontal (odometry that is not planar, "
                  "e.g. handheld)")
      ->capture_default_str();
  cmd->add_option("--odom-tilt-sigma-deg", o.odom_tilt_sigma_deg,
                  "Pose-guess roll/pitch noise (degrees); 0 = as yaw (odometry that is not planar)")
      ->capture_default_str();
  cmd->add_option("--loop-gate-sigmas", o.loop_gate_sigmas,
                  "Let a loop correct its chained guess by this many odometry sigmas (0 = off)")
      ->capture_default_str();
  cmd->add_option("--stages", args->stages,
                  "Stages after reading, a comma list: register, interpret (planes, fronts, "
                  "handles, cabinets), episodes (CAPTURE/interactions: joints, trajectories), "
                  "mesh (textured surface: mesh.glb/.obj/.ply); or all")
      ->capture_default_str();
  cmd->add_option("--mesh-triangles", o.meshing.surface.target_triangles,
                  "Mesh stage: decimate to at most this many triangles (0 = keep Poisson's)")
      ->capture_default_str();
  cmd->add_option("--mesh-depth", o.meshing.surface.poisson_depth,
                  "Mesh stage: Poisson octree depth (cell = extent / 2^depth)")
      ->capture_default_str();
  cmd->add_flag("--no-loops", args->no_loops,
                "Only chain consecutive views (no loop edges, no pose graph)");
  cmd->add_flag("--no-pose-guess", args->no_pose_guess,
                "Ignore odometry/VIEWPOINT; use features and ICP only");
  cmd->add_option("--threads", o.preprocess.threads, "Worker threads")->capture_default_str();
  cmd->callback([args, &ctx]() { ctx.run = [args, &ctx]() { return RunImport(*args, ctx); }; });
}

}  // namespace somkb::cli
