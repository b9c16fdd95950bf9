# Suite family "out-and-back" (issue 19): out along a straight and a curve, then back on the same
# path (the return legs against the taught direction); about 13 m taught, 26 m repeated.
name: out_and_back
world_seed: 25
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 6.0
    - place: B
    - arc: {radius: 4.0, angle: 60}
    - straight: 3.0
    - place: C
repeat:
  itinerary: [A, B, C, B, A]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 250.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
