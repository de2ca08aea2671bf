#include "cgal_repair.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <vector>

#include "colonsim/common/error.h"

namespace colonsim::geometry::internal {
namespace {

namespace pmp = CGAL::Polygon_mesh_processing;
namespace sms = CGAL::Surface_mesh_simplification;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Halfedge = SurfaceMesh::Halfedge_index;

// orients the soup and builds the halfedge mesh; counts the triangles turned
SurfaceMesh OrientedMesh(const Mesh& in, int* reoriented) {
  std::vector<Point> points;
  points.reserve(in.vertices_mm.size());
  for (const auto& v : in.vertices_mm) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(in.triangles.size());
  for (const auto& t : in.triangles)
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]), static_cast<std::size_t>(t[2])});
  const std::vector<std::vector<std::size_t>> before = polygons;
  pmp::orient_polygon_soup(points, polygons);
  // a pinched vertex may be split into copies (same position): compare positions
  *reoriented = 0;
  for (size_t f = 0; f < polygons.size(); ++f) {
    const Point& a = points[before[f][0]];
    int k = 0;
    while (k < 3 && points[polygons[f][k]] != a) ++k;
    if (k < 3 && points[polygons[f][(k + 1) % 3]] != points[before[f][1]]) ++*reoriented;
  }
  SurfaceMesh mesh;
  pmp::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  return mesh;
}

// drops every piece but the largest (the wall; the centreline is checked to
// run inside it afterwards)
void KeepLargestPiece(SurfaceMesh& mesh, IntakeReport* r) {
  const int before = static_cast<int>(mesh.number_of_faces());
  r->components_dropped = static_cast<int>(pmp::keep_largest_connected_components(mesh, 1));
  r->component_triangles_dropped = before - static_cast<int>(mesh.number_of_faces());
}

double CycleDiameter(const SurfaceMesh& mesh, Halfedge h, int* edges) {
  CGAL::Bbox_3 box;
  *edges = 0;
  for (Halfedge e : CGAL::halfedges_around_face(h, mesh)) {
    box += mesh.point(mesh.source(e)).bbox();
    ++*edges;
  }
  const double dx = box.xmax() - box.xmin(), dy = box.ymax() - box.ymin(), dz = box.zmax() - box.zmin();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void FillHoles(SurfaceMesh& mesh, double max_hole_mm, const std::string& path, IntakeReport* r) {
  std::vector<Halfedge> cycles;
  pmp::extract_boundary_cycles(mesh, std::back_inserter(cycles));
  // refuse before changing anything: the message names the largest offender
  for (Halfedge h : cycles) {
    int edges = 0;
    const double d = CycleDiameter(mesh, h, &edges);
    if (d > max_hole_mm) {
      const Point& p = mesh.point(mesh.source(h));
      char where[96];
      std::snprintf(where, sizeof where, "%.0f mm across (%d edges) near (%.0f, %.0f, %.0f) mm", d, edges, p.x(),
                    p.y(), p.z());
      throw Error("colon mesh " + path + ": a hole " + where + " is larger than intake.max_hole_diameter_mm " +
                  std::to_string(static_cast<int>(max_hole_mm)) +
                  "; it cannot be closed as colon wall (close it in a mesh editor, or raise the limit)");
    }
  }
  for (Halfedge h : cycles) {
    int edges = 0;
    r->largest_hole_mm = std::max(r->largest_hole_mm, CycleDiameter(mesh, h, &edges));
    std::vector<SurfaceMesh::Face_index> faces;
    std::vector<SurfaceMesh::Vertex_index> vertices;
    pmp::triangulate_refine_and_fair_hole(mesh, h, std::back_inserter(faces), std::back_inserter(vertices));
    if (!faces.empty()) ++r->holes_filled;
  }
}

void Simplify(SurfaceMesh& mesh, int target_triangles, IntakeReport* r) {
  if (target_triangles <= 0 || static_cast<int>(mesh.number_of_faces()) <= target_triangles) return;
  r->simplified_from = static_cast<int>(mesh.number_of_faces());
  // a closed triangle mesh has 3/2 edges per face
  sms::Count_stop_predicate<SurfaceMesh> stop(static_cast<std::size_t>(target_triangles) * 3 / 2);
  sms::edge_collapse(mesh, stop);
  mesh.collect_garbage();
}

}  // namespace

void RepairSurface(Mesh& out, double max_hole_mm, int target_triangles, const std::string& path,
                   IntakeReport* r) {
  SurfaceMesh mesh = OrientedMesh(out, &r->reoriented);
  r->stitched_edges = static_cast<int>(pmp::stitch_borders(mesh));
  KeepLargestPiece(mesh, r);
  FillHoles(mesh, max_hole_mm, path, r);
  mesh.collect_garbage();
  r->closed = CGAL::is_closed(mesh);
  if (r->closed && !pmp::is_outward_oriented(mesh)) {
    pmp::reverse_face_orientations(mesh);
    r->reoriented = static_cast<int>(mesh.number_of_faces()) - r->reoriented;
  }
  Simplify(mesh, target_triangles, r);
  // a mesh that needed nothing keeps its own vertex order in every triangle
  // (CGAL may start a face at another corner), so models stay bitwise as given
  if (r->reoriented == 0 && r->stitched_edges == 0 && r->components_dropped == 0 && r->holes_filled == 0 &&
      r->simplified_from == 0)
    return;

  out.vertices_mm.clear();
  out.triangles.clear();
  out.vertices_mm.reserve(mesh.number_of_vertices());
  for (auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    out.vertices_mm.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  for (auto f : mesh.faces()) {
    Eigen::Vector3i t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) t[k++] = static_cast<int>(v.idx());
    out.triangles.push_back(t);
  }
}

}  // namespace colonsim::geometry::internal
