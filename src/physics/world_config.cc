#include "colonsim/physics/world_config.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "colonsim/common/error.h"

namespace colonsim::physics {

WorldConfig FromConfig(const Config& config) {
  WorldConfig w;
  w.substeps = config.GetInt("substeps", w.substeps, 1, 64);

  const Config c = config.Section("capsule");
  CapsuleSpec& cap = w.capsule;
  cap.mass_kg = c.GetDouble("mass_kg", cap.mass_kg, 1e-4, 1.0);
  cap.length_mm = c.GetDouble("length_mm", cap.length_mm, 5, 200);
  cap.diameter_mm = c.GetDouble("diameter_mm", cap.diameter_mm, 2, 60);
  cap.angular_drag = c.GetDouble("angular_drag", cap.angular_drag, 0, 100);

  const Config d = config.Section("drive");
  DriveSpec& dr = w.drive;
  dr.max_force_n = d.GetDouble("max_force_n", dr.max_force_n, 1e-3, 20);
  dr.max_torque_n_mm = d.GetDouble("max_torque_n_mm", dr.max_torque_n_mm, 1e-3, 500);
  dr.lead_relax_s = d.GetDouble("lead_relax_s", dr.lead_relax_s, 1e-3, 100);
  dr.position_bandwidth_rad_s =
      d.GetDouble("position_bandwidth_rad_s", dr.position_bandwidth_rad_s, 1, 1000);
  dr.lateral_hold = d.GetDouble("lateral_hold", dr.lateral_hold, 0, 1);
  dr.rotation_bandwidth_rad_s =
      d.GetDouble("rotation_bandwidth_rad_s", dr.rotation_bandwidth_rad_s, 1, 1000);

  const Config l = config.Section("wall");
  WallSpec& wa = w.wall;
  wa.support_pa_per_mm = l.GetDouble("support_pa_per_mm", wa.support_pa_per_mm, 1e-3, 1e4);
  wa.stiffening_mm = l.GetDouble("stiffening_mm", wa.stiffening_mm, 1, 1000);
  wa.anchor_factor = l.GetDouble("anchor_factor", wa.anchor_factor, 1, 100);
  wa.anchor_blend_mm = l.GetDouble("anchor_blend_mm", wa.anchor_blend_mm, 0, 500);
  wa.natural_frequency_rad_s =
      l.GetDouble("natural_frequency_rad_s", wa.natural_frequency_rad_s, 1, 1000);
  wa.damping_ratio = l.GetDouble("damping_ratio", wa.damping_ratio, 0, 10);
  wa.link_stiffness = l.GetDouble("link_stiffness", wa.link_stiffness, 1e-3, 1);
  wa.friction = l.GetDouble("friction", wa.friction, 0, 2);
  wa.link_iterations = l.GetInt("link_iterations", wa.link_iterations, 1, 50);
  wa.patch_half_window_mm =
      l.GetDouble("patch_half_window_mm", wa.patch_half_window_mm, 30, 2000);
  wa.patch_recentre_mm = l.GetDouble("patch_recentre_mm", wa.patch_recentre_mm, 1, 500);
  wa.pinned_band_mm = l.GetDouble("pinned_band_mm", wa.pinned_band_mm, 0, 100);
  wa.patch_reach_mm = l.GetDouble("patch_reach_mm", wa.patch_reach_mm, 0, 500);
  wa.relax_time_s = l.GetDouble("relax_time_s", wa.relax_time_s, 1e-3, 10);
  wa.margin_mm = l.GetDouble("margin_mm", wa.margin_mm, 0.01, 10);
  wa.sdf_voxel_mm = l.GetDouble("sdf_voxel_mm", wa.sdf_voxel_mm, 0.1, 100);
  wa.open_radius_mm = l.GetDouble("open_radius_mm", wa.open_radius_mm, 0, 50);

  const Config g = config.Section("guard");
  GuardSpec& gu = w.guard;
  gu.perforation_mm = g.GetDouble("perforation_mm", gu.perforation_mm, 1, 200);
  gu.hysteresis_mm = g.GetDouble("hysteresis_mm", gu.hysteresis_mm, 0, 100);
  gu.max_node_displacement_mm =
      g.GetDouble("max_node_displacement_mm", gu.max_node_displacement_mm, 1, 1000);
  Validate(w);
  return w;
}

void Validate(const WorldConfig& w) {
  auto fail = [](const std::string& what) {
    throw colonsim::Error("physics config: " + what);
  };
  if (w.substeps < 1) fail("substeps must be >= 1");
  if (w.capsule.length_mm <= w.capsule.diameter_mm)
    fail("capsule length_mm must exceed diameter_mm (a capsule, not a sphere)");
  if (w.guard.hysteresis_mm >= w.guard.perforation_mm)
    fail("guard hysteresis_mm must be below perforation_mm");
  if (w.guard.max_node_displacement_mm <= w.guard.perforation_mm)
    fail("guard max_node_displacement_mm must exceed perforation_mm");
  if (w.wall.pinned_band_mm * 2 >= w.wall.patch_half_window_mm)
    fail("wall pinned_band_mm is too wide for patch_half_window_mm");
  if (w.wall.patch_recentre_mm + w.capsule.length_mm >= w.wall.patch_half_window_mm)
    fail("wall patch_half_window_mm must exceed patch_recentre_mm + capsule length");
}

}  // namespace colonsim::physics
