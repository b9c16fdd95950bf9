# The part of lost.yaml one busy 2-core machine runs in about 20 minutes: the short scenario as taught
# and at night, each good and with every injected failure (8 runs).
#   rosrun rosstuhl_sim suite $(rospack find rosstuhl_sim)/config/suites/lost_smoke.yaml
name: lost_smoke
scenarios: [short]
appearances:
  - {}
  - {sky: night, gain: 0.8, gamma: 1.2, noise_sigma: 4.0}
faults: [none, kidnap, cover, freeze]
seeds: [0]
laws: [feedforward]          # the default law
timeout: 600
