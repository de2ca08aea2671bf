# The variant of the authors' released code (github.com/Ameyapores/DVC) where
# it differs from the paper: a 84x84 observation and a larger reward scale.
env:
  image_size: 84                # px (authors' code; paper: 128)
reward:
  centring_scale: 3             # C (authors' code; paper: 1)
  lost_reward: -3               # per step with no lumen (authors' code; paper: -1)
  caecum_reward: 5000           # at the caecum (authors' code; paper: 10)
  back_at_start_reward: 0       # no penalty back at the start (authors' code; paper: -10)
