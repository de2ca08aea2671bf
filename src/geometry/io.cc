#include "colonsim/geometry/io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "colonsim/common/csv.h"
#include "colonsim/common/error.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace fs = std::filesystem;

namespace {

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// a PLY whose header is cut or whose counts the file cannot hold is refused
// here: assimp's PLY reader can spin on such a header
void CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  if (in.gcount() < 4 || std::string(magic, 3) != "ply") return;
  const auto size = fs::file_size(path);
  in.seekg(0);
  std::string line;
  size_t header_bytes = 0, elements = 0;
  bool ended = false;
  while (!ended && header_bytes < (1u << 16) && std::getline(in, line)) {
    header_bytes += line.size() + 1;
    std::istringstream words(line);
    std::string word, name;
    words >> word;
    if (word == "end_header") ended = true;
    if (word != "element") continue;
    long long count = -1;
    words >> name >> count;
    if (!words || count < 0)
      throw Error("colon mesh " + path + ": PLY header line '" + line + "' is not 'element NAME COUNT' (is the file cut?)");
    // saturated past the file's size, so a sum of huge counts cannot wrap
    const size_t n = std::min<unsigned long long>(static_cast<unsigned long long>(count), size + 1);
    elements = std::min<size_t>(elements + n, size + 1);
  }
  if (!ended)
    throw Error("colon mesh " + path + ": its PLY header has no end_header (the file is cut or not a PLY)");
  // every element takes at least one byte (binary) or two (ASCII "0\n")
  if (elements > size - std::min<size_t>(size, header_bytes))
    throw Error("colon mesh " + path + ": its PLY header declares " +
                (elements > size ? "more elements than the file has bytes" : std::to_string(elements) + " elements") +
                " but only " + std::to_string(size - std::min<size_t>(size, header_bytes)) +
                " bytes follow it (the file is cut)");
}

Mesh LoadMesh(const std::string& path) {
  if (!fs::exists(path)) throw Error("colon mesh " + path + ": no such file (check the path, or run `colonsim colons generate`)");
  if (fs::is_directory(path)) throw Error("colon mesh " + path + ": is a folder, not a mesh file");
  CheckPlyHeader(path);
  Assimp::Importer importer;
  // no vertex joining here: intake welds by position alone (assimp keeps an
  // STL's per-face normals apart, so its joining leaves a soup). No assimp
  // triangulation either: on a corrupt face list it reads out of bounds or
  // aborts on an assertion, so polygons are fanned below. Validation refuses
  // faces that index past the vertices (a cut binary PLY).
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode)
    throw Error("colon mesh " + path + ": cannot read it (" + importer.GetErrorString() +
                "); any format assimp reads works: PLY, OBJ, STL, ...");
  Mesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices_mm.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error("colon mesh " + path + ": vertex " + std::to_string(v) +
                    " has a NaN or infinite coordinate (repair the mesh)");
      mesh.vertices_mm.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines carry no wall
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= am->mNumVertices)
          throw Error("colon mesh " + path + ": face " + std::to_string(f) + " names vertex " +
                      std::to_string(face.mIndices[k]) + " of " + std::to_string(am->mNumVertices) +
                      " (is the file cut or corrupt?)");
      // a polygon (a wall's quads are convex) as a fan from its first corner
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
        mesh.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[k],
                                    base + face.mIndices[k + 1]);
    }
  }
  if (mesh.triangles.empty())
    throw Error("colon mesh " + path + ": it has no triangles (a colon wall must be a surface mesh)");
  Eigen::Vector3f lo = mesh.vertices_mm[0], hi = lo;
  for (const auto& v : mesh.vertices_mm) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  if (size < 150.0)
    throw Error("colon mesh " + path + ": it spans only " + Fmt(size) +
                " units; colonsim expects millimetres (a colon spans 200-600 mm): scale a mesh in metres by 1000, in centimetres by 10");
  if (size > 5000.0)
    throw Error("colon mesh " + path + ": it spans " + Fmt(size) +
                " units; colonsim expects millimetres (a colon spans 200-600 mm): is it in micrometres?");
  return mesh;
}

void CheckCenterlineInside(const ColonModel& model, const std::string& cl_path) {
  if (!IsClosed(model.mesh)) return;  // parity needs a closed surface
  const auto& pts = model.centerline.points_mm();
  const int samples = 40;
  int outside = 0, first_out = -1;
  for (int k = 0; k < samples; ++k) {
    // skip the very ends, where a centreline may touch a cap
    const int i = static_cast<int>((pts.size() - 1) * (0.02 + 0.96 * k / (samples - 1.0)));
    if (!InsideSurface(model.mesh, model.mesh.vertices_mm, pts[i])) {
      ++outside;
      if (first_out < 0) first_out = i;
    }
  }
  if (outside > samples / 10)
    throw Error("centerline " + cl_path + ": it leaves the mesh (" + std::to_string(outside) + " of " +
                std::to_string(samples) + " sampled points are outside the wall, first at row " +
                std::to_string(first_out + 1) + ", " + Fmt(model.centerline.arc_mm(first_out)) +
                " mm from the rectum); is it the centreline of this mesh, in the same frame and units?");
}

// writes beside the target and renames it into place, so a stop or a full
// disk never leaves a cut colon file that a later load would trip over
void WriteWhole(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error("colon output " + path + ": cannot write it (check the folder's permissions and free space)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error("colon output " + path + ": cannot move " + tmp + " into place (" + ec.message() + ")");
}

// every centreline point lies near the mesh's bounding box: a corrupt
// coordinate is refused before the slow repair, and before the measures walk a
// centreline that is mostly one stray segment
void CheckCenterlineNearMesh(const ColonModel& model, const std::string& cl_path) {
  constexpr float kMarginMm = 50;
  Eigen::Vector3f lo = model.mesh.vertices_mm[0], hi = lo;
  for (const auto& v : model.mesh.vertices_mm) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  lo.array() -= kMarginMm;
  hi.array() += kMarginMm;
  const auto& pts = model.centerline.points_mm();
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f p = pts[i].cast<float>();
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) continue;
    char where[128];
    std::snprintf(where, sizeof where, "(%.1f, %.1f, %.1f)", pts[i].x(), pts[i].y(), pts[i].z());
    throw Error("centerline " + cl_path + ": it leaves the mesh (point " + std::to_string(i + 1) + " " + where +
                " mm lies more than 50 mm outside the mesh's bounds); is it the centreline of this mesh, in the "
                "same frame and units?");
  }
}

// landmarks mark where segments start: each lies on the centreline (the
// physics' anchoring and the plots look them up by arc)
void CheckLandmarksOnCenterline(const ColonModel& model, const std::string& lm_path, const std::string& cl_path) {
  const double length = model.centerline.length_mm();
  for (const Landmark& l : model.landmarks)
    if (!(l.arc_mm >= -1.0 && l.arc_mm <= length + 1.0))
      throw Error("landmarks " + lm_path + ": '" + l.name + "' at " + Fmt(l.arc_mm) +
                  " mm is not on the centreline " + cl_path + " (0-" + Fmt(length) +
                  " mm); fix or delete the landmarks, or give the centreline they belong to");
}

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

std::string Beside(const std::string& mesh_path, const std::string& suffix) {
  const fs::path p(mesh_path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

std::vector<Landmark> LoadLandmarksCsv(const std::string& path) {
  const CsvFile f =
      CsvFile::Read(path, "landmarks", "a header name,arc_mm, then a row per landmark (fix or delete the file)");
  const int name = f.Column("name"), arc = f.Column("arc_mm");
  std::vector<Landmark> out;
  for (size_t r = 0; r < f.num_rows(); ++r) out.push_back({f.Text(r, name), f.Double(r, arc)});
  return out;
}

}  // namespace

Centerline LoadCenterlineCsv(const std::string& path) {
  const CsvFile f = CsvFile::Read(
      path, "centerline",
      "a header x_mm,y_mm,z_mm, then a point per row, rectum first (give one with --centerline, or put "
      "<stem>_centerline.csv beside the mesh)");
  const int col[3] = {f.Column("x_mm"), f.Column("y_mm"), f.Column("z_mm")};
  std::vector<Eigen::Vector3d> pts;
  for (size_t r = 0; r < f.num_rows(); ++r) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      p[k] = f.Double(r, col[k]);
      if (!std::isfinite(p[k])) f.Fail(r, col[k], "a NaN or infinite coordinate");
    }
    pts.push_back(p);
  }
  if (pts.size() < 2) throw Error("centerline " + path + ": it needs at least two points, rectum first");
  Centerline c(std::move(pts));
  if (c.length_mm() < 100.0)
    throw Error("centerline " + path + ": it is only " + Fmt(c.length_mm()) +
                " units long; colonsim expects millimetres (a colon is 1-1.5 m)");
  // the measures walk the centreline in mm steps: a corrupt coordinate must
  // not make that walk endless
  if (c.length_mm() > 20000.0)
    throw Error("centerline " + path + ": it is " + Fmt(c.length_mm()) +
                " units long; colonsim expects millimetres (a colon is 1-2.5 m): is a coordinate corrupt, or "
                "the file in micrometres?");
  return c;
}

LoadOptions FromConfig(const Config& colon_section) {
  LoadOptions o;
  const Config in = colon_section.Section("intake");
  IntakeConfig& i = o.intake;
  i.weld_tolerance_mm = in.GetDouble("weld_tolerance_mm", i.weld_tolerance_mm, 1e-6, 1.0);
  i.max_hole_diameter_mm = in.GetDouble("max_hole_diameter_mm", i.max_hole_diameter_mm, 0.0, 1000.0);
  i.max_triangles_per_mm = in.GetDouble("max_triangles_per_mm", i.max_triangles_per_mm, 1.0, 1e6);
  const Config ins = colon_section.Section("insufflation");
  InsufflationConfig& f = o.insufflation;
  f.enabled = ins.GetBool("enabled", f.enabled);
  f.inflated_median_mm = ins.GetDouble("inflated_median_mm", f.inflated_median_mm, 0.0, 200.0);
  f.target_radius_mm = ins.GetDouble("target_radius_mm", f.target_radius_mm, 1.0, 200.0);
  f.min_gap_mm = ins.GetDouble("min_gap_mm", f.min_gap_mm, 0.0, 50.0);
  f.neighbour_arc_mm = ins.GetDouble("neighbour_arc_mm", f.neighbour_arc_mm, 1.0, 1000.0);
  f.facing_min_cos = ins.GetDouble("facing_min_cos", f.facing_min_cos, -1.0, 1.0);
  f.smoothing_mm = ins.GetDouble("smoothing_mm", f.smoothing_mm, 0.0, 500.0);
  f.axis_smoothing_mm = ins.GetDouble("axis_smoothing_mm", f.axis_smoothing_mm, 0.0, 200.0);
  f.bend_window_mm = ins.GetDouble("bend_window_mm", f.bend_window_mm, 0.5, 200.0);
  f.bend_reach = ins.GetDouble("bend_reach", f.bend_reach, 0.0, 1.0);
  f.max_dent_slope = ins.GetDouble("max_dent_slope", f.max_dent_slope, 0.01, 10.0);
  f.surface_smoothing_mm = ins.GetDouble("surface_smoothing_mm", f.surface_smoothing_mm, 0.0, 100.0);
  f.max_factor = ins.GetDouble("max_factor", f.max_factor, 1.0, 20.0);
  f.max_repair_passes = ins.GetInt("max_repair_passes", f.max_repair_passes, 0, 100);
  return o;
}

ColonModel LoadColon(const std::string& mesh_path, const std::string& centerline_path, const LoadOptions& options,
                     LoadReport* report) {
  ColonModel model;
  model.name = Stem(mesh_path);
  model.source_path = mesh_path;
  model.mesh = LoadMesh(mesh_path);
  const std::string cl = centerline_path.empty() ? Beside(mesh_path, "_centerline.csv") : centerline_path;
  if (!fs::exists(cl))
    throw Error("colon " + mesh_path + ": no centreline found at " + cl +
                " (give one with --centerline FILE.csv: x_mm,y_mm,z_mm per row, rectum first)");
  model.centerline = LoadCenterlineCsv(cl);
  CheckCenterlineNearMesh(model, cl);
  LoadReport done;
  done.intake = RepairMesh(model.mesh, model.centerline.length_mm(), options.intake, mesh_path);
  const std::string lm = Beside(mesh_path, "_landmarks.csv");
  if (fs::exists(lm)) model.landmarks = LoadLandmarksCsv(lm);
  CheckLandmarksOnCenterline(model, lm, cl);
  CheckCenterlineInside(model, cl);
  FinalizeColon(model);
  if (options.insufflation.enabled) done.insufflation = Insufflate(model, options.insufflation);
  if (report) *report = done;
  return model;
}

std::string ResolveColonPath(const std::string& name_or_path) {
  if (name_or_path.size() == 2 && name_or_path[0] == 'C' && name_or_path[1] >= '0' && name_or_path[1] <= '3')
    return std::string(COLONSIM_ROOT) + "/assets/colons/" + name_or_path + ".ply";
  if (!fs::exists(name_or_path) && name_or_path.find('/') == std::string::npos &&
      name_or_path.find('.') == std::string::npos)
    throw Error("colon '" + name_or_path + "': not a model name (C0, C1, C2, C3) nor an existing file");
  return name_or_path;
}

ColonModel LoadNamedColon(const std::string& name_or_path, const std::string& centerline_path,
                          const LoadOptions& options, LoadReport* report) {
  // a generated colon of the realistic family: built, not read (closed, and
  // insufflated by the generator itself as `options` asks)
  uint64_t seed = 0;
  if (ParseGeneratedSpec(name_or_path, &seed)) {
    RealisticParams p;
    p.seed = seed;
    p.insufflation = options.insufflation;
    if (report) *report = LoadReport{};
    return GenerateRealisticColon(p, "gen_realistic_" + std::to_string(seed));
  }
  ColonModel m = LoadColon(ResolveColonPath(name_or_path), centerline_path, options, report);
  if (name_or_path.size() == 2 && name_or_path[0] == 'C') m.name = name_or_path;
  return m;
}

void SaveColon(const ColonModel& model, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("colon output " + dir + ": cannot create the folder (" + ec.message() + "); choose a writable place");
  const std::string base = (fs::path(dir) / model.name).string();
  std::ostringstream ply;
  ply << "ply\nformat ascii 1.0\ncomment colonsim generated colon " << model.name << ", units mm\n"
      << "element vertex " << model.mesh.vertices_mm.size() << "\nproperty float x\nproperty float y\n"
      << "property float z\nelement face " << model.mesh.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  char buf[96];
  for (const auto& v : model.mesh.vertices_mm) {
    std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f\n", v.x(), v.y(), v.z());
    ply << buf;
  }
  for (const auto& t : model.mesh.triangles) ply << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  WriteWhole(base + ".ply", ply.str());
  std::ostringstream cl;
  cl << "x_mm,y_mm,z_mm\n";
  for (const auto& p : model.centerline.points_mm()) {
    std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f\n", p.x(), p.y(), p.z());
    cl << buf;
  }
  WriteWhole(base + "_centerline.csv", cl.str());
  std::ostringstream lm;
  lm << "name,arc_mm\n";
  for (const auto& l : model.landmarks) lm << l.name << ',' << Fmt(l.arc_mm) << '\n';
  WriteWhole(base + "_landmarks.csv", lm.str());
}

}  // namespace colonsim::geometry
