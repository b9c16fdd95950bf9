# Suite family "moved objects" (issue 19): between teach and repeat 30 % of the movable objects
# were shifted and 10 % removed (landmarks stay); about 22 m, three places.
name: moved_objects
world_seed: 28
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 5.0
    - arc: {radius: 4.0, angle: -90}
    - straight: 4.0
    - place: B
    - arc: {radius: 3.0, angle: 90}
    - straight: 4.0
    - place: C
repeat:
  itinerary: [A, B, C]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9, moved_fraction: 0.3, removed_fraction: 0.1, seed: 5}
  timeout: 200.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
