# colonsim's navigation task with the paper's values (Pore et al., "Colonoscopy
# Navigation using End-to-End Deep Visuomotor Control"). Every key is optional:
# an absent key keeps the default shown; an unknown key is an error.
env:
  image_size: 128               # px, square observation (paper; authors' code: 84)
  control_hz: 30                # Hz, control and camera rate (paper: 30 fps)
  horizon_steps: 10000          # steps, episode length limit (paper)
  insertion_mm_s: 10            # mm/s, forward speed while the lumen is detected (paper)
  insertion_needs_lumen: true   # -, insert only while the lumen is detected (paper); false: always (oracle runs)
  rotation_deg_s: 30            # deg/s, tip rotation of an action +-1 (ours)
  caecum_margin_mm: 70          # mm, caecum reached once the tip is in it: the last 70 mm, the generated colons' caecum segment (ours; 30 asked for the dead-end pole, where no lumen is left to see and the paper's insertion rule stops)
  start_arc_mm: 40              # mm, reset puts the tip this far along the centreline (ours)
  back_at_start_advance_mm: 20  # mm, "back at the start" counts only after this progress (ours)
  random_start_fraction: 0      # -, training: start anywhere up to this fraction of the centreline (ours; paper: 0)
  reversal_end_mm: 0            # mm, end as back at the start this far behind the furthest arc (ours; 0: off, paper)
  failure_perforations: 10      # count, perforation events that fail the episode (ours: "heavily")
  failure_displacement_mm: 60   # mm, wall displacement that fails it at once (ours: 2x perforation)
  reset_position_noise_mm: 2    # mm, std of the start position perturbation (ours)
  reset_angle_noise_deg: 5      # deg, std of the start direction perturbation (ours)
reward:
  centring_scale: 1             # C in C (1 - |P_L - P_c| / D_max) (paper; authors' code: 3)
  d_max_fraction: 0.5           # D_max / image width: 64 px at 128 (paper)
  lost_reward: -1               # per step with no lumen detected (paper; authors' code: -3)
  caecum_reward: 10             # at the caecum, ends the episode (paper; authors' code: 5000)
  back_at_start_reward: -10     # back at the start, ends the episode (paper; authors' code: none)
  progress_reward_per_mm: 0     # per mm of centreline reached for the first time (ours; paper: 0)
  failure_reward: 0             # added on failure (ours: the paper gives none)
rule_based:
  beta_per_px: 0.0625           # eq. (1) gain, action units per px of error at 128 px (ours)
  continuous: false             # rotate by beta*error, or round it onto {-1,0,+1} (ours)
supervision:                    # eval --supervised: the paper's protocol with a simulated user
  search_steps: 50              # steps without a lumen before DVC asks for the user (paper: 50)
  search_steps_rule_based: 0    # the rule-based controller asks at once (paper)
  unsafe_wall_mm: 15            # mm, wall pushed this far: the user overrides (ours; half a perforation)
  reversal_mm: 15               # mm, tip this far behind its furthest arc: overrides (ours)
  handback_ld: 0.25             # -, the user hands back once the lumen is this centred (ours)
  lookahead_mm: 30              # mm, the user steers at the centreline this far ahead (ours)
  deadband_deg: 3               # deg, the user leaves smaller errors alone (ours)
