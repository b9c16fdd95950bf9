# The pipeline of dissertation Figure 3.11 (rosparam list form).
- ReducedVerticalFOV: {max_fov: 50.0, min_fov: -40.0}
- Unwrap: None
- LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
- LBP: {points: 4, radius: 20.0, type: DEFAULT}
