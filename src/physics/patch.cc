// The simulated patch of wall around the capsule: a btSoftBody of the mesh
// nodes within an arc window, its outer band pinned; rest-shape springs; and
// our own node-vs-capsule contact (Bullet's SDF contact tunnels, see FACTS).
#include <algorithm>
#include <cmath>

#include "world_impl.h"

namespace colonsim::physics {

void World::Impl::BuildPatch(double center_arc) {
  SyncFromPatch();
  if (patch) {
    world->removeSoftBody(patch.get());
    patch.reset();
  }
  const WallSpec& ws = cfg.wall;
  const double lo = center_arc - ws.patch_half_window_mm;
  const double hi = center_arc + ws.patch_half_window_mm;
  const double band = ws.pinned_band_mm;
  const double first_arc = wall.sorted_arc_mm.front(), last_arc = wall.sorted_arc_mm.back();

  // new roles from the window; old dynamic nodes that leave turn kinematic
  const std::vector<int> old_nodes = std::move(patch_nodes);
  for (int g : old_nodes) {
    role[g] = NodeRole::kOutside;
    local[g] = -1;
  }
  patch_nodes.clear();
  dynamic_local.clear();
  const auto [k0, k1] = wall.ArcRange(lo, hi);
  std::vector<btVector3> x;
  std::vector<btScalar> m;
  for (int k = k0; k < k1; ++k) {
    const int g = wall.by_arc[k];
    const double s = wall.arc_mm[g];
    // no pinned band at the colon's ends: nothing lies beyond them
    const bool in_band = (s < lo + band && lo > first_arc) || (s >= hi - band && hi < last_arc);
    const bool dynamic = !in_band && wall.mass_kg[g] > 0;
    local[g] = static_cast<int>(patch_nodes.size());
    role[g] = dynamic ? NodeRole::kDynamic : NodeRole::kPinned;
    if (dynamic) dynamic_local.push_back(local[g]);
    patch_nodes.push_back(g);
    x.push_back(ToBt(wall.rest_mm[g]));
    m.push_back(dynamic ? static_cast<btScalar>(wall.mass_kg[g]) : btScalar(0));
  }
  for (int g : old_nodes) {
    if (role[g] == NodeRole::kDynamic) continue;
    vel[g].setZero();
    if (!relaxing_flag[g] && pos[g] != wall.rest_mm[g]) {
      relaxing_flag[g] = 1;
      relaxing.push_back(g);
    }
  }
  // dynamic nodes are simulated, not relaxed kinematically
  std::vector<int> still;
  for (int g : relaxing) {
    if (role[g] == NodeRole::kDynamic) {
      relaxing_flag[g] = 0;
    } else {
      still.push_back(g);
    }
  }
  relaxing.swap(still);
  patch_center_arc = center_arc;

  patch = std::make_unique<btSoftBody>(&world->getWorldInfo(), static_cast<int>(x.size()),
                                       x.data(), m.data());
  btSoftBody& sb = *patch;
  sb.m_materials[0]->m_kLST = static_cast<btScalar>(ws.link_stiffness);
  sb.m_materials[0]->m_kAST = 0;
  sb.m_materials[0]->m_kVST = 0;
  sb.m_cfg.piterations = ws.link_iterations;
  sb.m_cfg.viterations = 0;
  sb.m_cfg.diterations = 0;
  sb.m_cfg.kDP = 0;  // damping is in our rest springs
  sb.m_cfg.kDG = 0;
  sb.m_cfg.kLF = 0;
  sb.m_cfg.kMT = 0;
  sb.m_cfg.collisions = 0;  // contact is ours (ResolveContacts)
  sb.getCollisionShape()->setMargin(static_cast<btScalar>(ws.margin_mm));
  // links from mesh edges with at least one dynamic end; rest lengths from
  // the rest positions the body was built with
  for (int g : patch_nodes) {
    for (int e : wall.node_edges[g]) {
      const auto [a, b] = wall.edges[e];
      const int other = a == g ? b : a;
      if (local[other] < 0 || other < g) continue;  // each edge once, from its lower end
      if (role[a] != NodeRole::kDynamic && role[b] != NodeRole::kDynamic) continue;
      sb.appendLink(local[a], local[b]);
    }
  }
  sb.updateConstants();
  sb.m_bUpdateRtCst = false;
  // then the current state
  for (size_t i = 0; i < patch_nodes.size(); ++i) {
    const int g = patch_nodes[i];
    btSoftBody::Node& n = sb.m_nodes[static_cast<int>(i)];
    n.m_x = n.m_q = ToBt(pos[g]);
    n.m_v = role[g] == NodeRole::kDynamic ? ToBt(vel[g]) : btVector3(0, 0, 0);
    n.m_f.setZero();
  }
  // triangles for the guard's crossing test
  patch_triangles.clear();
  for (const auto& t : model.mesh.triangles) {
    if (local[t[0]] >= 0 && local[t[1]] >= 0 && local[t[2]] >= 0)
      patch_triangles.emplace_back(local[t[0]], local[t[1]], local[t[2]]);
  }
  world->addSoftBody(patch.get(), 2, 0);  // no Bullet collision pairs
}

void World::Impl::SyncFromPatch() {
  if (!patch) return;
  for (int l : dynamic_local) {
    const int g = patch_nodes[l];
    const btSoftBody::Node& n = patch->m_nodes[l];
    pos[g] = ToEigen(n.m_x);
    vel[g] = ToEigen(n.m_v);
    surface[g] = pos[g].cast<float>();
  }
}

void World::Impl::ApplyRestSprings(double h) {
  const double zeta2 = 2.0 * cfg.wall.damping_ratio;
  const double inv_s2 = 1.0 / (cfg.wall.stiffening_mm * cfg.wall.stiffening_mm);
  for (int l : dynamic_local) {
    const int g = patch_nodes[l];
    btSoftBody::Node& n = patch->m_nodes[l];
    const Eigen::Vector3d disp = ToEigen(n.m_x) - wall.rest_mm[g];
    const double w2 = wall.omega2[g] * (1.0 + disp.squaredNorm() * inv_s2);
    const double damp = zeta2 * std::sqrt(w2);
    const Eigen::Vector3d v = ToEigen(n.m_v);
    // backward Euler on x'' = -w2 x - damp x': stable at any stiffness
    const Eigen::Vector3d v_new = (v - h * w2 * disp) / (1.0 + h * damp + h * h * w2);
    n.m_v = ToBt(v_new);
  }
}

namespace {

// Moller-Trumbore for a segment: true if it crosses the triangle's interior
bool SegmentCrosses(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-12) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d t0 = o - a;
  const double u = t0.dot(p) * inv;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = t0.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  const double t = e2.dot(q) * inv;
  return t >= 0 && t <= 1;
}

}  // namespace

bool World::Impl::CrossesWallOddly(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  const Eigen::Vector3d mid = 0.5 * (from + to), dir = to - from;
  // a triangle can only cross if one of its corners is near the segment
  const double reach = 0.5 * dir.norm() + 30.0;
  const double reach2 = reach * reach;
  int crossings = 0;
  for (const auto& t : patch_triangles) {
    const btVector3& a = patch->m_nodes[t[0]].m_x;
    if ((ToEigen(a) - mid).squaredNorm() > reach2) continue;
    if (SegmentCrosses(from, dir, ToEigen(a), ToEigen(patch->m_nodes[t[1]].m_x),
                       ToEigen(patch->m_nodes[t[2]].m_x)))
      ++crossings;
  }
  return crossings % 2 == 1;
}

}  // namespace colonsim::physics
