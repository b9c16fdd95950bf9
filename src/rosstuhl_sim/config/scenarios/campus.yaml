# A campus network of about 1.2 km in six routes, each taught as a memory of its own (issue 20.3;
# docs/simulation.md, "Route networks"): a loop (ring_east + ring_west), an avenue and a cross
# street (T junctions at E and W, an X at C), two out-and-back dead ends (spur, west_road).
# Written by `rosrun rosstuhl_sim route_network campus FILE`; edit the generator, not this file.
name: campus
world_seed: 31
route:
  start: [0.0, 0.0, 0.0]
  legs:
  - {place: S}
  - {straight: 94.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {straight: 54.0}
  - {place: E}
  - {straight: 54.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {straight: 94.0}
  - {place: N}
routes:
- name: ring_west
  start: [0.0, 120.0, 180.0]
  legs:
  - {place: N}
  - {straight: 94.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {straight: 54.0}
  - {place: W}
  - {straight: 54.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {straight: 94.0}
  - {place: S}
- name: avenue
  start: [0.0, 0.0, 0.0]
  legs:
  - {place: S}
  - arc: {radius: 6.0, angle: 90.0}
  - {straight: 54.0}
  - {place: C}
  - {straight: 54.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {place: N}
- name: cross
  start: [-100.0, 60.0, 0.0]
  legs:
  - {place: W}
  - {straight: 106.0}
  - {place: C}
  - {straight: 94.0}
  - {place: E}
- name: spur
  start: [100.0, 60.0, 90.0]
  legs:
  - {place: E}
  - arc: {radius: 6.0, angle: -90.0}
  - {straight: 60.0}
  - {place: D1}
  - {straight: 60.0}
  - {place: D2}
- name: west_road
  start: [-226.0, 54.0, 0.0]
  legs:
  - {place: G2}
  - {straight: 60.0}
  - {place: G1}
  - {straight: 60.0}
  - arc: {radius: 6.0, angle: 90.0}
  - {place: W}
teach: {speed: 0.5, lookahead: 1.0}
repeat:
  itinerary: [S, E, N, W, S, C, E, D1, D2, D1, E, C, W, G1, G2, G1, W, N, C, S]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 7200.0
camera: {calibration: sim_fisheye.yaml, height: 1.3, rate: 8.0}
teach_appearance: {}
