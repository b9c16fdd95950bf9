# Grey panorama at 2.5 deg/px, compared with SAD.
- Grayscale: None
- ReducedVerticalFOV: {max_fov: 45.0, min_fov: 0.0}
- Unwrap: None
- LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
