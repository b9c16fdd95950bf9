# Alternative for open, static scenes with changing light (dissertation 5.7.1, Garden
# memories: vertical Sobel gradients at 2.5 deg/px with the SAD were the best
# performers there, reaching r@p1 = 0.9 at eps = 4; LBP did poorly).
pipeline:
  - ReducedVerticalFOV: {min_fov: -40.0, max_fov: 50.0}
  - Unwrap: None
  - LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
  - Sobel: {dx: 1, dy: 0, ksize: 3}
idf: sad
