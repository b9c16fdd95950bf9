# A small route network for tests (issue 20.3): main road A-J-B, a branch J-C at a T junction,
# a link C-B closing a loop; three memories, about 60 m.  The repeat (48 m) turns a quarter on
# the spot at J and at C, each a change of memory.  Written by
# `rosrun rosstuhl_sim route_network junctions FILE`.
name: junctions
world_seed: 33
route:
  start: [0.0, 0.0, 0.0]
  legs:
  - {place: A}
  - {straight: 15.0}
  - {place: J}
  - {straight: 12.0}
  - {place: B}
routes:
- name: branch
  start: [15.0, 0.0, 90.0]
  legs:
  - {place: J}
  - {straight: 12.0}
  - {place: C}
- name: link
  start: [15.0, 12.0, 0.0]
  legs:
  - {place: C}
  - {straight: 6.0}
  - arc: {radius: 6.0, angle: -90.0}
  - {straight: 6.0}
  - {place: B}
teach: {speed: 0.5, lookahead: 1.0}
repeat:
  itinerary: [A, J, C, B]
  start_offset: 0.2
  start_yaw_deg: 5.0
  appearance: {gain: 0.9}
  timeout: 400.0
camera: {calibration: sim_fisheye.yaml, height: 1.3, rate: 8.0}
teach_appearance: {}
