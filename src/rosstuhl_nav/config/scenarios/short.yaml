# A short scenario for the closed-loop rostest (about 12 m, one 3 m-radius quarter turn, three places).
# Before the localizer's odometry gate this turn failed in some runs (the hypothesis fell back to a
# snapshot from before the turn); docs/navigation.md.
name: short
world_seed: 3
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 5.0
    - place: B
    - arc: {radius: 3.0, angle: 90}
    - straight: 3.0
    - place: C
teach:
  speed: 0.5
  lookahead: 1.0
repeat:
  itinerary: [A, B, C]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 120.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
