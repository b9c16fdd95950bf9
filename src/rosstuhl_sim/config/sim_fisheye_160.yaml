# The simulated camera of sim_fisheye.yaml at 160 x 160 px: enough for
# 144 x 36 panoramas at 2.5 deg/px (about 1.9 px per 2.5 deg at the
# horizon), and about 4x cheaper to render; for memories of many
# thousand snapshots (the relocalization benchmark, docs/performance.md).
projection: naive
model: ROSStuhl simulated SP360 (160 px)
version: "sim-2026-12-23"
optics: fisheye
orientation: upward
mount_yaw_deg: 0.0
width: 160
height: 160
pole: [79.5, 79.5]
radius: 79.0           # valid data inside [px]
border_radius: 79.875  # where the angle to the axis reaches fov / 2 [px]
fov: 3.7350046         # 214 deg
