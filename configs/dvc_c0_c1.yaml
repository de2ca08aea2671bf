# DVC_C0+C1: 1M steps on C0, then 500k on C1 from that policy (Pore et al.).
ppo:
  num_envs: 4                   # envs stepped together (ours: 2 per core)
  threads: 2                    # threads of the one pool that steps the envs and runs the network and Adam (ours: one per core)
  checkpoint_every_steps: 100000  # env steps between checkpoints (ours)
  keep_checkpoint_every_steps: 500000  # env steps: also keep the checkpoint past each multiple (the end of the C0 stage) (ours)
  seed: 1                       # run seed (ours)
net:
  input_size: 128               # px (paper)
stages:
  - name: C0
    colons: C0                  # (paper)
    steps: 1000000              # env steps (paper)
  - name: C1
    colons: C1                  # (paper)
    steps: 500000               # env steps (paper)
