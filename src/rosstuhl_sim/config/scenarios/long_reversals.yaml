# Suite family "long route with reversals" (issue 19): about 60 m with an S-bend of 2.5 m radius,
# a 15 m straight and two more turns; the repeat starts mid-route (C), drives to the end (E) and
# back past its start to B: three legs against the taught direction.
name: long_reversals
world_seed: 26
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 8.0
    - arc: {radius: 2.5, angle: 90}
    - arc: {radius: 2.5, angle: -90}
    - place: B
    - straight: 15.0
    - place: C
    - arc: {radius: 3.0, angle: -90}
    - straight: 8.0
    - place: D
    - arc: {radius: 5.0, angle: 60}
    - straight: 6.0
    - place: E
repeat:
  itinerary: [C, D, E, D, C, B]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {sky: forest, gain: 0.9}
  timeout: 450.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
