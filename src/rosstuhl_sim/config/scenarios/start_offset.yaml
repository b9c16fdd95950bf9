# Suite family "start offsets" (issue 19): the repeat starts 0.6 m beside the first place, yawed
# 20 degrees away from the route; about 18 m with one quarter turn, three places.
name: start_offset
world_seed: 29
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 7.0
    - place: B
    - arc: {radius: 3.0, angle: 90}
    - straight: 6.0
    - place: C
repeat:
  itinerary: [A, B, C]
  start_offset: 0.6
  start_yaw_deg: -20.0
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
