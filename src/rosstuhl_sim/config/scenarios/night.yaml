# Suite family "night" (issue 19): taught under the default overcast sky, repeated under the
# night sky with a dark gain and more sensor noise; about 24 m with two turns, three places.
name: night
world_seed: 27
route:
  start: [0.0, 0.0, 0.0]
  legs:
    - place: A
    - straight: 6.0
    - arc: {radius: 3.0, angle: 90}
    - straight: 4.0
    - place: B
    - arc: {radius: 4.0, angle: -60}
    - straight: 5.0
    - place: C
repeat:
  itinerary: [A, B, C]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {sky: night, gain: 0.8, gamma: 1.2, noise_sigma: 4.0}
  timeout: 200.0
teach:
  speed: 0.5
  lookahead: 1.0
camera:
  calibration: sim_fisheye.yaml
  height: 1.3
  rate: 8.0
teach_appearance: {}
