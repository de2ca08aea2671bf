# CI regression of the shipped DVC_C0 policy (tools/regression.sh: C0, 3
# episodes, seed 1). Measured when the policy was shipped (the paper-config
# run): success 1.00, average LD 0.133, perforations 0.00, progress 0.938. A failure means the sim or the learner changed how
# this policy navigates; if the change is intended, re-measure and update
# these limits.
success_min: 0.66               # share of episodes reaching the caecum (measured 1.00; one miss of 3 tolerated)
average_ld_max: 0.25            # mean LD while detected, measured 0.133
perforations_max: 3.0           # perforation events per episode, measured 0.00 (the seed-1 policy: 0.67)
progress_min: 0.90              # furthest centreline fraction, measured 0.938 (the caecum is reached at 0.938)
