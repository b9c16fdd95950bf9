# Lost detection (issue 19.1, docs/performance.md "When the chair is lost"): good repeats under other
# appearances must not abort; a kidnap 5 m off the route, a covered camera and a frozen camera, each
# injected after 70 % of the route, must bring the chair to a standstill within 2 s and abort the goal.
#   rosrun rosstuhl_sim suite $(rospack find rosstuhl_sim)/config/suites/lost.yaml
# 2 scenarios x 4 appearances x 4 faults = 32 runs, about 2-3 min each on a 2-core machine.
name: lost
scenarios: [short, night]
appearances:
  - {}
  - {sky: night, gain: 0.8, gamma: 1.2, noise_sigma: 4.0}
  - {gain: 0.6, gamma: 1.5, noise_sigma: 6.0}
  - {moved_fraction: 0.3, removed_fraction: 0.1, seed: 2}
faults: [none, kidnap, cover, freeze]
seeds: [0]
laws: [feedforward]          # the default law
timeout: 900
