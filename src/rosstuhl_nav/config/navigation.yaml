# Parameters of the route-following system (navigation.launch loads this file with
# <rosparam>; pass your own copy with params_file:=...).  One section per node, one key
# per private parameter ~key; the values are the defaults of each node's parameter
# dataclass (tests/test_node_params.py holds them equal), documented in
# docs/navigation.md.  `.inf` is "off" wherever a bound can be off.
# The anchors (&name / *name) keep values that two nodes must share equal.

recorder:
  storage_root: &storage_root ""     # "": $ROS_HOME/rosstuhl
  snapshot_distance: 0.5             # [m]
  snapshot_turn_deg: 15.0            # [deg] also a snapshot after this much turning; .inf: by distance only
  flush_period: 1.0                  # [s] most data a kill can lose
  min_free_mb: 500.0                 # [MiB] start refuses with less free space
  calibrate_tau: true                # the new memory's own tau after each demonstration
  tau_margin: 2.0                    # tau = margin x the taught views' r@p1 threshold
  topics:                            # [topic, type] pairs recorded into raw/
    - [sensors/omnicamera/image_raw, sensor_msgs/Image]
    - [sensors/omnicamera/omni_info, omnicam/OmniCameraInfo]
    - [odom, nav_msgs/Odometry]
    - [xeno/status, rosstuhl_base/XenoStatus]
    - [gps/fix, sensor_msgs/NavSatFix]
    - [imu/data, sensor_msgs/Imu]
    - [xeno/panel_events, rosstuhl_base/PanelEvent]

indexer:
  storage_root: *storage_root
  image_topic: sensors/omnicamera/image_raw
  scan_period: 2.0                   # [s]; .inf: rescan only on request

planner:
  index_timeout: 5.0                 # [s]
  max_places: 100
  max_snapshots: &max_snapshots 0    # 0: no limit on the number (the aligner refuses what RAM cannot hold)
  max_experiences: 3                 # other experiences per segment (same places, taught the same way); 0: none

image_aligner:
  storage_root: *storage_root
  idf: ""                            # "": visual_navigation/idf of the pipeline file
  threads: 0                         # VCA threads; 0: all cores
  half_window: &half_window 5        # snapshots each side of the hypothesis
  subcolumn: true
  off_route: true
  off_route_half_width_deg: 45.0
  max_snapshots: *max_snapshots
  cascade_file: &cascade_file ""     # a runtime cascade (TVCC) of `omnicam evaluate cascade`; the aligner runs it
  picture_width: 360                 # [px] each snapshot's picture for the GUI (aligner/picture); 0: none
  global_index_above: 20000          # memories of more snapshots: whole-memory views coarse to fine; 0: never
  global_candidates: 256             # snapshots the exact VCA sees in such a view (omnicam.relocalize)
  packed: true                       # loads read each memory's pack, snapshots/SESSION.KEY.pack (made on its first load)
  knowledge_transfer: true           # snapshots of another camera than the live one: compare what both see (4.5.2)

localizer:
  half_window: *half_window
  min_travel: 0.2                    # [m]
  tau: .inf                          # one tau for every memory; .inf: not set (see docs/navigation.md)
  tau_file: ""
  memory_tau: true
  cascade_file: *cascade_file        # the localizer takes stage 0's tau from it
  failure_time: 3.0                  # [s]
  relocalize: false
  max_advance_per_m: 4.0             # .inf: no bound
  gate: 0.6                          # [m] .inf: off
  gate_per_m: 0.1                    # [m/m]
  gate_gain: 0.5                     # how far a new hypothesis pulls odometry's position along the memory to it
  end_m: 0.15                        # [m] the last place counts once odometry's position is this near it; .inf: off
  # Lost detection (docs/navigation.md, "When the chair is lost"): slow down, stop, then fail.
  lost_contrast: 0.98                # best / median IDF of the window above this: doubtful; .inf: off
  lost_contrast_off: 0.9             # above this with the best snapshot off odometry: doubtful (.inf: off)
  lost_off_m: 1.5                    # [m] memory travel from odometry's position that is "off odometry"
  lost_min_window: 4                 # fewer snapshots compared: no contrast evidence
  lost_stale_travel: 0.25            # [m] identical results over this much odometry: frozen view; .inf: off
  lost_slow_scale: 0.4               # speed scale while doubtful (or above tau)
  lost_stop_after: 0.3               # [s] doubtful this long (and lost_stop_frames results in a row): stop
  lost_stop_frames: 2
  lost_recover_frames: 2             # good results in a row that end a doubt
  lost_recover_margin: 0.15          # ... each with a contrast at most this above the baseline's (.inf: any)
  lost_baseline_results: 32          # the baseline: over this many good results before the doubt (fewer: none)
  lost_baseline_percentile: 90.0     # ... this percentile of their contrasts (and best IDFs)
  lost_rise_margin: 0.2              # off odometry is doubtful only with a best IDF over (1 + this) x the baseline's
  lost_rise_frames: 3                # ... that best IDF the median of the last this many results'
  lost_tau_stops: false              # true: above tau is doubtful too (the dissertation's eq. 4.2 stops)

route_following_controller:
  rotate_threshold_deg: 30.0
  max_linear: 0.5                    # [m/s]
  full_speed_heading_deg: 10.0
  angular_gain: 1.0                  # [1/s]
  max_angular: 0.6                   # [rad/s]
  rotate_speed: 0.4                  # [rad/s]
  timeout: 0.5                       # [s]
  law: feedforward                   # feedforward, converging or heading (the dissertation's)
  max_correction_deg: 20.0
  offset_scale: 1.0
  join_correction_deg: 40.0          # feedforward law: the correction's bound while joining the route
  join_snapshots: 6                  # ... which ends when Tx changes side or this many snapshots on
  lookahead_m: 0.5                   # [m] feedforward law: taught path ahead whose curvature it uses
  max_curvature: 2.0                 # [rad/m]
  curvature_deadband: 0.1            # [rad/m] taken off |curvature| (odometry's yaw drift)
  end_gain: 0.5                      # [1/s] feedforward law: linear <= max(end_speed, end_gain * path left)
  end_speed: 0.15                    # [m/s]
  rate: 20.0                         # [Hz]

route_following_server:
  service_timeout: 10.0              # [s]
  no_progress_s: 30.0                # [s]
  max_turn_in_place_deg: 360.0
  min_travel_m: 1.0                  # [m]
  settle_count: 3
  settle_m: 0.15                     # [m] snapshots this close (travel) before the last count as the last
  require_autonomous_mode: true
  stop_after_s: 1.0                  # [s]
  stop_rate: 20.0                    # [Hz]
