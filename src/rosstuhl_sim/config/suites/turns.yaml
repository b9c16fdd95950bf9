# Issue 19.2 side by side: the tight-turn families under the converging law and the feedforward law
# (the taught turn rate from the memory's odometry), the same memory, the same chair seeds
# (docs/performance.md, "Tight turns"):
#   rosrun rosstuhl_sim suite $(rospack find rosstuhl_sim)/config/suites/turns.yaml
# 2 scenarios x 3 chair seeds x 2 laws = 12 runs, about 3-5 min each on a 2-core machine.
name: turns
scenarios: [opposite_turns, tight_s_bend]
seeds: [0, 1, 2]
laws: [converging, feedforward]
timeout: 900
