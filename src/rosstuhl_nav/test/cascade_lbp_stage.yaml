# cascade.test's deeper stage: the synthetic pipeline, then LBP (P = 8, R = 1) with the PLD.
# Textons do not change when the light dims: on a darker re-drive the raw SAD of
# pipeline_synthetic.yaml rejects every view and this stage accepts them.
pipeline:
  - ReducedVerticalFOV: {min_fov: -40.0, max_fov: 50.0}
  - Unwrap: None
  - LowResolution: {azimuth_resolution: 5.0, elevation_resolution: 5.0}
  - LBP: {points: 8, radius: 1.0}
idf: pld
