# Suite family "figure-eight" (issue 19): a left circle and a right circle of 3 m radius that
# touch where the route starts, so A's spot is passed three times (C and E lie on it too, with
# the same heading); about 38 m, five places.
name: figure_eight
world_seed: 24
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - arc: {radius: 3.0, angle: 180}
    - place: B
    - arc: {radius: 3.0, angle: 180}
    - place: C
    - arc: {radius: 3.0, angle: -180}
    - place: D
    - arc: {radius: 3.0, angle: -180}
    - place: E
repeat:
  itinerary: [A, B, C, D, E]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 300.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
