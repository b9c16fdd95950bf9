# Suite family "loop" (issue 19): a rounded square of 3 m corner radius that returns to its first
# place with the same heading and goes on; the spot of A is passed twice (repeated views).
# About 51 m, four places; the repeat drives round the loop and on to D.
name: loop
world_seed: 23
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 6.0
    - place: B
    - arc: {radius: 3.0, angle: 90}
    - straight: 6.0
    - arc: {radius: 3.0, angle: 90}
    - straight: 6.0
    - place: C
    - arc: {radius: 3.0, angle: 90}
    - straight: 6.0
    - arc: {radius: 3.0, angle: 90}
    - straight: 5.0
    - place: D
repeat:
  itinerary: [A, B, C, D]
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
