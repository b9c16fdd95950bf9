# One tight turn with reversed legs, one run: what suite_smoke's test runs on a 2-worker Dask
# LocalCluster (the same path as a real cluster).
name: smoke
scenarios: [opposite_turns]
seeds: [0]
laws: [converging]
timeout: 600
