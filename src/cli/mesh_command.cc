// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb mesh CLOUD.ply --out DIR`: the import's mesh stage on a cloud from
// elsewhere (an oriented PLY or PCD): Poisson surface trimmed by sample
// density, decimated, with vertex colours from the cloud (no views, so no
// carving and no atlas), written as DIR/mesh.glb, mesh.obj, mesh.ply.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "somkb/mapping/mesh.h"

namespace somkb::cli {
namespace {

struct MeshArgs {
  std::string cloud;
  std::string out;
  mapping::MeshOptions options;
};

int RunMesh(const MeshArgs& a, const CliContext& ctx) {
  auto cloud = mapping::ReadPointCloud(a.cloud);
  if (!cloud.ok()) return Fail("mesh: " + cloud.status().message());
  mapping::MeshProgress progress;
  if (!ctx.quiet)
    progress = [](const std::string& stage, std::size_t done, std::size_t total) {
      if (done == total) std::fprintf(stderr, "%s done\n", stage.c_str());
    };
  auto mesh = mapping::BuildMapMesh(*cloud, {}, a.options, progress);
  if (!mesh.ok()) return Fail(a.cloud + ": " + mesh.status().message());
  if (auto st = mapping::WriteMapMesh(*mesh, a.out); !st.ok()) return Fail(st.message());
  if (!ctx.quiet) {
    const auto& m = *mesh;
    std::printf(
        "meshed %zu points in %.1f s: %zu triangles (Poisson %zu, %zu trimmed far from "
        "the points)\n",
        cloud->size(), m.seconds, m.mesh.mesh.faces.size(), m.surface.poisson_triangles,
        m.surface.density_trimmed);
    for (const auto& f : m.files.all()) std::printf("wrote %s\n", f.c_str());
  }
  return 0;
}

}  // namespace

void RegisterMeshCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<MeshArgs>();
  auto& s = args->options.surface;
  CLI::App* cmd = app.add_subcommand(
      "mesh", "Reconstruct a trimmed, decimated mesh (glb, OBJ, PLY) from an oriented cloud");
  cmd->add_option("cloud", args->cloud, "Point cloud with normals (.ply or .pcd)")->required();
  cmd->add_option("--out", args->out, "Folder for mesh.glb, mesh.obj, mesh.ply")->required();
  cmd->add_option("--triangles", s.target_triangles, "Decimate to at most this many (0 = keep)")
      ->capture_default_str();
  cmd->add_option("--depth", s.poisson_depth, "Poisson octree depth")->capture_default_str();
  cmd->add_option("--trim", s.trim_distance, "Remove faces farther than this from every point (m)")
      ->capture_default_str();
  cmd->add_option("--threads", s.threads, "Worker threads")->capture_default_str();
  cmd->callback([args, &ctx]() { ctx.run = [args, &ctx]() { return RunMesh(*args, ctx); }; });
}

}  // namespace somkb::cli
