// Reads WorldConfig from YAML (the physics section of configs/world.yaml).
// Keys, all optional, defaults as in world_types.h:
//   substeps: 4                      # per 1/30 s control step (ours)
//   capsule:
//     mass_kg: 0.020                 # kg (paper)
//     length_mm: 36                  # mm, caps included (paper)
//     diameter_mm: 14                # mm (paper)
//     angular_drag: 4                # 1/s angular velocity decay (paper, Unity angularDrag)
//   drive:
//     max_force_n: 1.0               # N, pushing force bound (ours)
//     max_torque_n_mm: 20.0          # N mm, steering torque bound (ours)
//     lead_relax_s: 0.3              # s, the magnet's lead decays, it stops pushing (ours)
//     position_bandwidth_rad_s: 150  # rad/s, magnet pull in position (ours)
//     lateral_hold: 0.2              # -, fraction of the pull sideways (ours)
//     rotation_bandwidth_rad_s: 150  # rad/s, magnet pull in orientation (ours)
//   wall:
//     support_pa_per_mm: 110         # Pa per mm, rest-shape spring of mobile parts (ours)
//     stiffening_mm: 40              # mm, spring x (1 + (d/this)^2), tissue stiffens (ours)
//     anchor_factor: 4.0             # x, anchored segments (ours, after the authors' SOFA scene)
//     anchor_blend_mm: 30            # mm, anchored/mobile transition (ours)
//     natural_frequency_rad_s: 30    # rad/s, mobile node on its rest spring; sets the mass (ours)
//     damping_ratio: 1.0             # of each node's rest spring (ours)
//     link_stiffness: 0.3            # Bullet kLST (ours)
//     friction: 0.0                  # capsule-mucosa Coulomb friction (ours, wet mucosa ~0.1-0.3)
//     link_iterations: 2             # Bullet position iterations (ours)
//     patch_half_window_mm: 70       # mm of arc simulated each side of the capsule (ours)
//     patch_recentre_mm: 20          # mm, patch rebuild distance (ours)
//     pinned_band_mm: 8              # mm, kinematic outer band of the patch (ours)
//     patch_reach_mm: 55             # mm, nodes this near the capsule join the patch, any arc (ours)
//     relax_time_s: 0.05             # s, nodes outside the patch back to rest (ours)
//     margin_mm: 0.5                 # mm, Bullet soft-body margin (ours; Bullet default 0.25 units)
//     sdf_voxel_mm: 5.0              # mm, Bullet sparse SDF voxel (ours)
//     open_radius_mm: 9.0            # mm, rest wall opened to this distance from the centreline (ours)
//   guard:
//     perforation_mm: 30             # mm (paper: perforation > 3 cm)
//     hysteresis_mm: 5               # mm, distinct events (ours)
//     max_node_displacement_mm: 60   # mm, safety clamp (ours)
#ifndef COLONSIM_PHYSICS_WORLD_CONFIG_H_
#define COLONSIM_PHYSICS_WORLD_CONFIG_H_

#include "colonsim/common/config.h"
#include "colonsim/physics/world_types.h"

namespace colonsim::physics {

// reads the keys above from `config` (a section); throws colonsim::Error on a
// wrong type or a value out of range
WorldConfig FromConfig(const Config& config);

// throws colonsim::Error if the values cannot run (e.g. an explicit damping
// too strong for the substep)
void Validate(const WorldConfig& config);

}  // namespace colonsim::physics

#endif  // COLONSIM_PHYSICS_WORLD_CONFIG_H_
