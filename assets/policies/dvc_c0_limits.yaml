# CI regression of the shipped DVC_C0 policy (tools/regression.sh: C0, 3
# episodes, seed 1). Measured at commit time: success 0.00, average LD 0.210,
# perforations 2.67, progress 0.140. A failure means the sim or the learner
# changed how this policy navigates; if the change is intended, re-measure
# and update these limits with the new figures.
success_min: 0.0                # share of episodes reaching the caecum (measured 0.00)
average_ld_max: 0.30            # mean LD while detected, measured 0.21 + 0.09
perforations_max: 6.0           # perforation events per episode, measured 2.67 + 3.3
progress_min: 0.09              # furthest centreline fraction, measured 0.140 - 0.05
