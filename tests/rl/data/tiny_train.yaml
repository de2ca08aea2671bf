# A training run small enough for a test (rl's trainer test, app's seeds
# test): 2 envs at 64 px, 200-step episodes, a checkpoint every 512 steps.
ppo:
  num_envs: 2                   # (test)
  threads: 2                    # (test: the two-thread pool must be reproducible too)
  time_horizon: 64              # steps per env per update (test)
  sequence_length: 16           # (test)
  minibatch_size: 32            # (test)
  epochs: 2                     # (test)
  checkpoint_every_steps: 512   # env steps (test)
net:
  input_size: 64                # px (test)
env:
  image_size: 64                # px (test)
  horizon_steps: 200            # steps (test)
stages:
  - name: C0
    colons: C0
    steps: 1024                 # env steps (test)
