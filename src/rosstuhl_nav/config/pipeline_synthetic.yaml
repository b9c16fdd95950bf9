# What the rostests use on the synthetic world of rosstuhl_nav.synthetic: raw grey
# levels at 5 deg/px with the SAD (on-route views SAD <= 6, another world >= 22).
pipeline:
  - ReducedVerticalFOV: {min_fov: -40.0, max_fov: 50.0}
  - Unwrap: None
  - LowResolution: {azimuth_resolution: 5.0, elevation_resolution: 5.0}
idf: sad
