// SPDX-License-Identifier: GPL-3.0-or-later
//
// Decimation by quadric edge collapse (CGAL Surface_mesh_simplification,
// Garland-Heckbert plane quadrics). This file links CGAL's GPL-3.0-or-later
// package, which makes the mapping module and the binaries linking it GPL
// (see LICENSE); the KB modules do not include it.
//
// Plane quadrics keep planar regions flat (collapsing inside a plane costs
// nothing off it) and CGAL's border quadrics (x100) keep the trimmed borders
// and the fronts' edges where they are.
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <array>
#include <vector>

#include "mapping/decimate_internal.h"

namespace somkb::mapping::internal {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;

}  // namespace

Status CollapseEdges(TriangleMesh& mesh, std::size_t target_triangles) {
  if (mesh.faces.size() <= target_triangles) return Status::Ok();
  std::vector<Kernel::Point_3> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    if (f[0] >= points.size() || f[1] >= points.size() || f[2] >= points.size())
      return InvalidArgumentError("mesh: a face refers to vertex " +
                                  std::to_string(std::max({f[0], f[1], f[2]})) + " of " +
                                  std::to_string(points.size()) + "; repair the mesh first");
    polygons.push_back({f[0], f[1], f[2]});
  }
  // Trimming leaves pieces that touch at one vertex (not a manifold);
  // orienting the soup duplicates such vertices so that the halfedge mesh
  // can hold them.
  PMP::orient_polygon_soup(points, polygons);
  Mesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
  if (sm.number_of_faces() == 0)
    return InvalidArgumentError("mesh: no face could be made into a halfedge mesh");
  SMS::GarlandHeckbert_plane_policies<Mesh, Kernel> policies(sm);
  // A closed-ish triangle mesh has about 1.5 edges per face.
  SMS::Count_stop_predicate<Mesh> stop(target_triangles * 3 / 2);
  SMS::edge_collapse(
      sm, stop,
      CGAL::parameters::get_cost(policies.get_cost()).get_placement(policies.get_placement()));
  sm.collect_garbage();
  TriangleMesh out;
  out.vertices.reserve(sm.number_of_vertices());
  for (Mesh::Vertex_index v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                              static_cast<float>(p.z()));
  }
  out.faces.reserve(sm.number_of_faces());
  for (Mesh::Face_index f : sm.faces()) {
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[k] = static_cast<std::uint32_t>(v.idx());
      ++k;
    }
    if (k == 3) out.faces.push_back(t);
  }
  mesh = std::move(out);
  return Status::Ok();
}

}  // namespace somkb::mapping::internal
