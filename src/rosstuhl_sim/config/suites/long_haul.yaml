# The long haul of issue 20.3 (docs/simulation.md, "Scenario suites"):
#   rosrun rosstuhl_sim suite $(rospack find rosstuhl_sim)/config/suites/long_haul.yaml --out suite_long_haul
# The campus (six memories, 1215 m, taught once by the first run) and its tour of 1789 m repeated with
# three chair seeds: 5.37 km asked for.  Targets: autonomy rate (the summary line) >= 99.9 %, every
# run's cross-track p95 <= 0.25 m.  Not run yet.  Takes hours: about 2500 simulated s of teaching and
# 4000-5000 of each repeat (about 3-3.5 h at the real-time factor of 1.45 measured teaching its first
# 288 m on a loaded 2-core machine); and disk: the recorder's raw bag is 21-31 GB per km taught
# (docs/performance.md), 26-38 GB for the campus, besides 3 GB of snapshots.
name: long_haul
scenarios: [campus]
seeds: [0, 1, 2]
laws: [feedforward]
timeout: 43200
