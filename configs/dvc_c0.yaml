# DVC_C0: the paper's agent trained on C0 for 1.5M steps (Pore et al., Table I).
# Sections env, reward, physics, camera and lumen take the keys of
# configs/env.yaml, world.yaml, camera.yaml and lumen.yaml (defaults apply).
ppo:
  num_envs: 4                   # envs stepped together (ours: 2 per core)
  threads: 2                    # threads of the one pool that steps the envs and runs the network and Adam (ours: one per core)
  time_horizon: 64              # steps per env per update (ML-Agents time_horizon)
  sequence_length: 64           # LSTM backprop window (ML-Agents default)
  minibatch_size: 64            # samples per gradient step (paper: batch size 64)
  epochs: 4                     # passes over the 256-step buffer = 4 minibatches each (paper)
  gamma: 0.99                   # discount (paper)
  gae_lambda: 0.95              # GAE lambda (ML-Agents default)
  clip_epsilon: 0.2             # PPO ratio and value clip (paper; ML-Agents clips the value by epsilon)
  learning_rate: 0.0003         # Adam step (paper)
  entropy_coef: 0.01            # beta (paper)
  value_coef: 0.5               # loss = policy + 0.5 value - beta entropy (ML-Agents)
  max_grad_norm: 0.5            # global gradient-norm clip (ours, as CleanRL)
  lr_schedule: linear           # learning rate decays to 0 over the run (ML-Agents default)
  entropy_schedule: linear      # beta decays to 1e-5 (ML-Agents beta_schedule)
  clip_schedule: linear         # epsilon decays to 0.1 (ML-Agents epsilon_schedule)
  normalize_advantages: true    # over the update buffer (ML-Agents)
  checkpoint_every_steps: 100000  # env steps between checkpoints (ours)
  keep_checkpoint_every_steps: 500000  # env steps: also keep the checkpoint past each multiple, to branch DVC_C0+C1 off at 1M (ours)
  seed: 1                       # run seed (ours)
net:
  input_size: 128               # px (paper)
  activation: relu              # rectified units (paper; ML-Agents: swish)
  use_prev_action: false        # previous actions into the LSTM (ML-Agents option)
stages:
  - name: C0
    colons: C0                  # training colon(s), comma-separated (paper: C0)
    steps: 1500000              # env steps (paper: 1.5M)
