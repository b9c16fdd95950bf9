# Suite family "people" (issue 19): taught in an empty world, repeated with 12 people walking
# across and beside the path (moving occluders, rosstuhl_sim.pedestrians; they step aside
# from the chair, 1 m); about 27 m with an S-bend and a quarter turn, three places.
name: people
world_seed: 31
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 5.0
    - arc: {radius: 3.0, angle: 60}
    - arc: {radius: 3.0, angle: -60}
    - straight: 5.0
    - place: B
    - arc: {radius: 2.5, angle: -90}
    - straight: 6.0
    - place: C
repeat:
  itinerary: [A, B, C]
  start_offset: 0.2
  start_yaw_deg: -5.0
  appearance: {people: 12, seed: 6}
  timeout: 220.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
