# Default representation for route following (docs/navigation.md, "Pipeline configurations").
# Dissertation chapter 5: panoramas of textons (LBP) at 2.5 deg/px compared with the
# PLD were the top performers on the urban Steglitz memories (5.7.1, Fig. 5.10:
# LBP with P = 7, R = 2.5 reached r@p1 = 0.92 at 2.5 deg/px), where moving objects
# were present; the VFOV is the one of Figure 3.11.
pipeline:
  - ReducedVerticalFOV: {min_fov: -40.0, max_fov: 50.0}
  - Unwrap: None
  - LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
  - LBP: {points: 7, radius: 2.5, type: DEFAULT}
idf: pld
