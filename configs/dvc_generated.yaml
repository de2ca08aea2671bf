# Beyond the paper: train on a distribution of generated colons, test on C0-C3.
net:
  input_size: 128               # px (paper)
stages:
  - name: generated
    generated: 32               # colons drawn by the generator (ours)
    generated_seed0: 1000       # their seeds are 1000.. (ours; C0-C3 use 0-3)
    complexity_lo: 0.0          # complexity range of the draw (ours)
    complexity_hi: 1.0
    steps: 1500000              # env steps (as the paper's budget)
