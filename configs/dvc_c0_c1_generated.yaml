# Beyond the paper: DVC_C0+C1 (configs/dvc_c0_c1_progress.yaml) continued for
# 500k steps on a distribution of generated colons, so that the sharp bends of
# C2 and C3 have been seen in shape, not only in kind. Its first 1.5M steps are
# those of dvc_c0_c1_progress.yaml, so `--from` that run's last checkpoint goes
# straight into the generated stage (the learning-rate schedule then spans 2M
# steps).
ppo:
  num_envs: 4                   # envs stepped together (ours: 2 per core)
  threads: 2                    # threads of the one pool that steps the envs and runs the network and Adam (ours: one per core)
  checkpoint_every_steps: 100000  # env steps between checkpoints (ours)
  seed: 1                       # run seed (ours)
env:
  random_start_fraction: 0.8    # -, starts anywhere up to 80% of the centreline (ours; paper: rectum)
  reversal_end_mm: 50           # mm, turning back this far ends the episode as back at the start (ours)
reward:
  progress_reward_per_mm: 1.0   # per mm of new centreline reached (ours; paper: 0)
net:
  input_size: 128               # px (paper)
stages:
  - name: C0
    colons: C0                  # (paper)
    steps: 1000000              # env steps (paper)
  - name: C1
    colons: C1                  # (paper)
    steps: 500000               # env steps (paper)
  - name: generated
    generated: 32               # colons drawn by the generator, none of them C0-C3 (ours)
    generated_seed0: 1000       # their seeds are 1000..1031 (ours; C0-C3 use 0-3)
    complexity_lo: 0.3          # complexity range of the draw: C1 is 0.33, C3 1.0 (ours)
    complexity_hi: 1.2
    steps: 500000               # env steps (ours)
