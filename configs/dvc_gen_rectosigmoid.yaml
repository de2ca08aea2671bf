# DVC_gen's branch onto the rectosigmoid: `colonsim train --config
# configs/dvc_gen_rectosigmoid.yaml --from assets/policies/dvc_gen.ckpt --out
# runs/NAME` goes on from DVC_gen at 4.0M steps (configs/dvc_gen.yaml) to
# 6.5M, PPO alone, with every start in the first 30% of the colon instead of
# 80%: most episodes meet the sigmoid and the rectosigmoid (progress
# 0.08-0.20), where the real colons and the family's test colons turn DVC_gen
# back. The Adam step and the entropy bonus go on from where DVC_gen's own
# schedule stood at 3.6M; the paper's 3e-4 and 0.01 on this run's schedule
# (1.1e-4 and 0.0038 at 4.0M) spread the policy out until it turns back in
# most episodes (assets/policies/metrics.md, "The generalisation table on the
# family of 0c4a261").
ppo:
  num_envs: 4                   # envs stepped together (ours: 2 per core)
  threads: 2                    # threads of the one pool that steps the envs and runs the network and Adam (ours: one per core)
  checkpoint_every_steps: 100000  # env steps between checkpoints (ours)
  seed: 1                       # run seed (ours)
  init_policy: assets/policies/dvc_c0_c1_progress.ckpt  # the weights the run starts from, Adam fresh (ours)
  teacher_coef: 1.0             # weight of the cross-entropy to the oracle's rotations, at the start (ours; Schmitt et al. 2018 start near 1)
  teacher_until: 0.5            # share of the run over which that weight falls linearly to 0 (ours)
  learning_rate: 0.000068       # Adam step at the run's start, linear to 0: 2.6e-5 at 4.0M, DVC_gen's step at 3.6M (ours; paper 3e-4)
  entropy_coef: 0.0023          # beta at the run's start, linear: 8.8e-4 at 4.0M, DVC_gen's at 3.6M (ours; paper 0.01)
env:
  insertion_needs_lumen: false  # -, the tip advances at 10 mm/s whatever the detector sees (ours; paper: only while the lumen is detected, under which not even the oracle's steering passes the first bends of a real colon)
  random_start_fraction: 0.3    # -, starts anywhere up to 30% of the centreline, most episodes meet the rectosigmoid (ours; paper: rectum)
  reversal_end_mm: 50           # mm, turning back this far ends the episode as back at the start (ours)
reward:
  progress_reward_per_mm: 1.0   # per mm of new centreline reached (ours; paper: 0)
  back_at_start_reward: -100    # turning back costs more than lost steps ever can, 1 / (1 - gamma) of -1 (ours; paper: -10)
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
net:
  input_size: 128               # px (paper)
stages:
  - name: realistic
    generated: 64               # colons of the realistic family, none of them C0-C3 or a test colon (ours)
    family: realistic           # geometry::GenerateRealisticColon: loops, flexures, folds from anatomy (ours)
    generated_seed0: 2000       # their seeds are 2000..2063; the generalisation table tests 5000..5019 (ours)
    steps: 6500000              # env steps (ours)
