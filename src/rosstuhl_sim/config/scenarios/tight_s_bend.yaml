# Suite family "tight S-bends" (issue 19): quarter turns of 2.5 m and 2 m radius back to back,
# each pair turning left then right; about 25 m, three places.
name: tight_s_bend
world_seed: 21
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 4.0
    - arc: {radius: 2.5, angle: 90}
    - arc: {radius: 2.5, angle: -90}
    - straight: 4.0
    - place: B
    - arc: {radius: 2.0, angle: 90}
    - arc: {radius: 2.0, angle: -90}
    - straight: 3.0
    - place: C
repeat:
  itinerary: [A, B, C]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 200.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
