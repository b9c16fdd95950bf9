# Naive model of the synthetic 96 x 96 test frames in frames/ (BSD-3-Clause, ours).
projection: naive
model: synthetic test camera
version: "2026-12-13"
optics: fisheye
orientation: upward
width: 96
height: 96
pole: [47.5, 47.5]
radius: 45.0
border_radius: 47.0
fov: 3.4906585  # 200 deg
