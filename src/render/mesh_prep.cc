#include "mesh_prep.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace colonsim::render::internal {

ArcOrder BuildArcOrder(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm) {
  ArcOrder order;
  const auto& tris = mesh.triangles;
  std::vector<float> arc(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    arc[t] = (vertex_arc_mm[tris[t][0]] + vertex_arc_mm[tris[t][1]] + vertex_arc_mm[tris[t][2]]) /
             3.0f;
  std::vector<uint32_t> perm(tris.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](uint32_t a, uint32_t b) { return arc[a] < arc[b]; });
  order.indices.reserve(tris.size() * 3);
  for (uint32_t t : perm)
    for (int k = 0; k < 3; ++k) order.indices.push_back(static_cast<uint32_t>(tris[t][k]));

  if (vertex_arc_mm.empty()) return order;
  auto [mn, mx] = std::minmax_element(vertex_arc_mm.begin(), vertex_arc_mm.end());
  order.min_arc_mm = *mn;
  const int bins = static_cast<int>((*mx - *mn) / ArcOrder::kBinMm) + 1;
  std::vector<Eigen::Vector3d> sum(bins, Eigen::Vector3d::Zero());
  std::vector<int> n(bins, 0);
  for (size_t v = 0; v < mesh.vertices_mm.size(); ++v) {
    int b = std::clamp(static_cast<int>((vertex_arc_mm[v] - *mn) / ArcOrder::kBinMm), 0, bins - 1);
    sum[b] += mesh.vertices_mm[v].cast<double>();
    ++n[b];
  }
  order.bin_centroid_mm.resize(bins);
  order.bin_valid.resize(bins);
  for (int b = 0; b < bins; ++b) {
    order.bin_valid[b] = n[b] > 0;
    if (n[b] > 0) order.bin_centroid_mm[b] = (sum[b] / n[b]).cast<float>();
  }
  return order;
}

int WallOrientation(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm,
                    const ArcOrder* order) {
  const auto& v = mesh.vertices_mm;
  double outward = 0, inward = 0, volume = 0;
  for (const auto& t : mesh.triangles) {
    Eigen::Vector3d a = v[t[0]].cast<double>(), b = v[t[1]].cast<double>(),
                    c = v[t[2]].cast<double>();
    Eigen::Vector3d n = (b - a).cross(c - a);
    volume += a.dot(b.cross(c));
    if (order == nullptr || vertex_arc_mm.empty()) continue;
    float arc = (vertex_arc_mm[t[0]] + vertex_arc_mm[t[1]] + vertex_arc_mm[t[2]]) / 3.0f;
    int bin = std::clamp(static_cast<int>((arc - order->min_arc_mm) / ArcOrder::kBinMm), 0,
                         static_cast<int>(order->bin_valid.size()) - 1);
    if (!order->bin_valid[bin]) continue;
    Eigen::Vector3d out = (a + b + c) / 3.0 - order->bin_centroid_mm[bin].cast<double>();
    // weight by area so tiny sliver triangles do not decide
    (n.dot(out) > 0 ? outward : inward) += n.norm();
  }
  if (outward + inward > 0) {
    if (outward > 0.8 * (outward + inward)) return 1;
    if (inward > 0.8 * (outward + inward)) return -1;
    return 0;
  }
  return volume > 0 ? 1 : (volume < 0 ? -1 : 0);
}

void BoundChunks(const std::vector<uint32_t>& indices, const std::vector<float>& interleaved,
                 std::vector<Eigen::AlignedBox3f>* boxes) {
  const size_t per_chunk = 3 * kChunkTriangles;
  boxes->resize((indices.size() + per_chunk - 1) / per_chunk);
  for (size_t c = 0; c < boxes->size(); ++c) {
    Eigen::AlignedBox3f& box = (*boxes)[c];
    box.setEmpty();
    const size_t end = std::min(indices.size(), (c + 1) * per_chunk);
    for (size_t i = c * per_chunk; i < end; ++i)
      box.extend(Eigen::Map<const Eigen::Vector3f>(interleaved.data() + 6 * static_cast<size_t>(indices[i])));
  }
}

void InterleavePositionsAndNormals(const std::vector<Eigen::Vector3f>& vertices_mm,
                                   const std::vector<Eigen::Vector3i>& triangles,
                                   std::vector<float>* out) {
  const size_t nv = vertices_mm.size();
  out->resize(nv * 6);
  float* d = out->data();
  for (size_t i = 0; i < nv; ++i) {
    d[6 * i + 0] = vertices_mm[i].x();
    d[6 * i + 1] = vertices_mm[i].y();
    d[6 * i + 2] = vertices_mm[i].z();
    d[6 * i + 3] = d[6 * i + 4] = d[6 * i + 5] = 0.0f;
  }
  // area-weighted sum of face normals; the shader normalises
  for (const auto& t : triangles) {
    const Eigen::Vector3f& a = vertices_mm[t[0]];
    Eigen::Vector3f n = (vertices_mm[t[1]] - a).cross(vertices_mm[t[2]] - a);
    for (int k = 0; k < 3; ++k) {
      float* p = d + 6 * static_cast<size_t>(t[k]) + 3;
      p[0] += n.x();
      p[1] += n.y();
      p[2] += n.z();
    }
  }
}

}  // namespace colonsim::render::internal
