# DVC_C0+C1 with the training aids of configs/dvc_c0_progress.yaml (ours): 1M
# steps on C0, then 500k on C1 from that policy (Pore et al.). Its first 1M
# steps are those of dvc_c0_progress.yaml (same seed, schedule over 1.5M), so
# `--from DVC_C0_RUN/checkpoints/step_0001000960.ckpt` (kept by its
# keep_checkpoint_every_steps) goes straight into the C1 stage.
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
