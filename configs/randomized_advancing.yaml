# The advancing task, every episode randomised: the tip advances at 10 mm/s
# all the time (the paper advances it only while the lumen is detected), the
# task DVC_gen trains on (configs/dvc_gen.yaml). For evaluation:
#   colonsim eval --config configs/randomized_advancing.yaml ...
# Every other key keeps the default of configs/env.yaml.
env:
  insertion_needs_lumen: false  # -, advance whatever the detector sees (ours; paper: only while the lumen is detected)
randomization:
  mucosa_colour: 0.2            # -, log, each albedo channel x0.82..1.22 (ours)
  texture: 0.3                  # -, log, vessel spacing x0.74..1.35, vessel and mottle strength x0.7..1.3 (ours)
  light_power: 0.4              # -, log, light x0.67..1.5 (ours)
  light_falloff: 0.3            # -, log, distance lit at full strength x0.74..1.35 (ours)
  specular: 0.5                 # -, log, highlight x0.61..1.65 (ours)
  exposure: 0.3                 # -, log, sensor gain x0.74..1.35 (ours)
  blur_deg_max: 0.5             # deg, blur sigma 0..0.5 deg, up to ~0.7 px at 128 px (ours)
  noise_levels_max: 6           # 8-bit levels, pixel noise std 0..6 (ours)
  wall_stiffness: 0.5           # -, log, rest springs x0.61..1.65 (ours)
  wall_damping: 0.5             # -, log, damping ratio x0.61..1.65 (ours)
  friction_max: 0.3             # -, capsule-mucosa friction 0..0.3, wet mucosa (ours)
  start_arc_mm: 30              # mm, start 0..30 mm further in (ours)
  start_tilt_deg: 10            # deg, start direction tilted 0..10 deg (ours)
