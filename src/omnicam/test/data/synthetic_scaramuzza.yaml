# Scaramuzza model of the 96 x 96 synthetic test views of chapter5_data.py (BSD-3-Clause, ours): rosstuhl_sim's
# sim_scaramuzza.yaml scaled from 640 to 96 px (f(rho) = -28.5 + 0.0175 rho^2: the horizon at 40.4 px).
projection: scaramuzza
model: synthetic Scaramuzza test camera
version: "2026-12-24"
optics: fisheye
orientation: upward
mount_yaw_deg: 0.0
width: 96
height: 96
pole: [47.5, 47.5]
radius: 46.0
poly: [-28.5, 0.0, 0.0175]
c: 1.0
d: 0.0
e: 0.0
