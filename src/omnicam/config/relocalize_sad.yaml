# Grey panorama 144 x 36 at 2.5 deg/px (elevations -15 .. 75 deg: the simulated
# 214 deg fisheye sees down to about -17 deg), compared with
# SAD: the relocalization benchmark's default (omnicam bench relocalize).
- Grayscale: None
- ReducedVerticalFOV: {min_fov: -15.0, max_fov: 75.0}
- Unwrap: None
- LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
