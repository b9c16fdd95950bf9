# Suite family "opposite turns" (issue 19): two 90-degree turns of 2 m radius in opposite
# directions with a short straight between, repeated from the end back to the start (both legs
# against the taught direction); about 16 m, three places.
name: opposite_turns
world_seed: 22
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 4.0
    - arc: {radius: 2.0, angle: 90}
    - straight: 3.0
    - place: B
    - arc: {radius: 2.0, angle: -90}
    - straight: 4.0
    - place: C
repeat:
  itinerary: [C, B, A]
  start_offset: -0.2
  start_yaw_deg: -5.0
  appearance: {gain: 1.1, gamma: 0.9}
  timeout: 200.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
