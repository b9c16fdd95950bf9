# The scenario families of issue 19 (docs/simulation.md, "Scenario suites"):
#   rosrun rosstuhl_sim suite $(rospack find rosstuhl_sim)/config/suites/families.yaml
# 10 scenarios x 3 chair seeds x 2 laws (the default and the dissertation's; the converging law beside the
# default on the tight turns: turns.yaml) = 60 runs, about 3-5 min each on a 2-core machine.
name: families
scenarios: [tight_s_bend, opposite_turns, loop, figure_eight, out_and_back, long_reversals, night,
            moved_objects, people, start_offset]
seeds: [0, 1, 2]
laws: [feedforward, dissertation]
timeout: 900
