<launch>
  <!-- The route-following system of ROSStuhl (dissertation 3.2): storage and recorder,
       indexer, planner, image aligner, localizer, controller and the FollowRoute server.
       Every name is relative: push the whole system into a namespace with <group ns>.
       See docs/navigation.md for every topic, service and parameter. -->
  <!-- Empty: $ROS_HOME/rosstuhl (~/.ros/rosstuhl when ROS_HOME is unset). -->
  <arg name="storage_root" default=""/>
  <!-- A YAML file with `pipeline:` (Figure 3.11 list) and `idf:` (ssd, sad, pld). -->
  <arg name="pipeline_file" default="$(find rosstuhl_nav)/config/pipeline_lbp.yaml"/>
  <arg name="snapshot_distance" default="0.5"/>
  <!-- Also a snapshot after this much turning [deg]; 0: by distance only (the dissertation's filter). -->
  <arg name="snapshot_turn_deg" default="15.0"/>
  <arg name="half_window" default="5"/>
  <arg name="min_travel" default="0.2"/>
  <!-- Failure detection (4.1): by default each memory's own tau, calibrated by the recorder after the
       demonstration (snapshots/<session>.tau.yaml, docs/navigation.md).  tau >= 0 or tau_file (a tau file of
       `omnicam evaluate calibrate`) sets one tau for every memory instead; memory_tau:=false with neither
       switches detection off. -->
  <arg name="tau" default="-1.0"/>
  <arg name="tau_file" default=""/>
  <arg name="memory_tau" default="true"/>
  <!-- A runtime cascade (TVCC, 4.2) of `omnicam evaluate cascade`: "" = the single pipeline. -->
  <arg name="cascade_file" default=""/>
  <!-- The recorder calibrates each new memory's tau (taught views, tau = tau_margin * their r@p1 threshold). -->
  <arg name="calibrate_tau" default="true"/>
  <arg name="tau_margin" default="2.0"/>
  <arg name="failure_time" default="3.0"/>
  <arg name="relocalize" default="false"/>
  <arg name="threads" default="0"/>
  <arg name="require_autonomous_mode" default="true"/>
  <arg name="max_linear" default="0.5"/>
  <!-- Steering (docs/navigation.md, "Closed-loop steering"): converging = heading + off-route
       correction; heading = the dissertation's law.  The other three are the rest of the
       closed-loop extensions: sub-column headings, Tx per snapshot, the hypothesis' advance bound. -->
  <arg name="law" default="converging"/>
  <arg name="subcolumn" default="true"/>
  <arg name="off_route" default="true"/>
  <arg name="max_advance_per_m" default="4.0"/>
  <arg name="monotone" default="false" doc="true: the hypothesis never moves back within a segment"/>
  <arg name="gate" default="1.0" doc="[m] odometry gate half-width of the localizer (a negative value or inf: off)"/>
  <arg name="gate_per_m" default="0.1" doc="[m/m] its growth per metre driven since the hypothesis last changed"/>

  <rosparam command="load" file="$(arg pipeline_file)" ns="visual_navigation"/>

  <node pkg="rosstuhl_nav" type="recorder_node" name="recorder" respawn="true">
    <param name="storage_root" value="$(arg storage_root)"/>
    <param name="snapshot_distance" value="$(arg snapshot_distance)"/>
    <param name="snapshot_turn_deg" value="$(arg snapshot_turn_deg)"/>
    <param name="calibrate_tau" value="$(arg calibrate_tau)"/>
    <param name="tau_margin" value="$(arg tau_margin)"/>
  </node>
  <node pkg="rosstuhl_nav" type="indexer_node" name="indexer" respawn="true">
    <param name="storage_root" value="$(arg storage_root)"/>
  </node>
  <node pkg="rosstuhl_nav" type="planner_node" name="planner" respawn="true"/>
  <node pkg="rosstuhl_nav" type="image_aligner_node" name="image_aligner" respawn="true">
    <param name="storage_root" value="$(arg storage_root)"/>
    <param name="half_window" value="$(arg half_window)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="subcolumn" value="$(arg subcolumn)"/>
    <param name="off_route" value="$(arg off_route)"/>
  </node>
  <node pkg="rosstuhl_nav" type="localizer_node" name="localizer" respawn="true">
    <param name="half_window" value="$(arg half_window)"/>
    <param name="min_travel" value="$(arg min_travel)"/>
    <param name="tau" value="$(arg tau)"/>
    <param name="tau_file" value="$(arg tau_file)"/>
    <param name="memory_tau" value="$(arg memory_tau)"/>
    <param name="cascade_file" value="$(arg cascade_file)"/>
    <param name="storage_root" value="$(arg storage_root)"/>
    <param name="failure_time" value="$(arg failure_time)"/>
    <param name="relocalize" value="$(arg relocalize)"/>
    <param name="max_advance_per_m" value="$(arg max_advance_per_m)"/>
    <param name="monotone" value="$(arg monotone)"/>
    <param name="gate" value="$(arg gate)"/>
    <param name="gate_per_m" value="$(arg gate_per_m)"/>
  </node>
  <node pkg="rosstuhl_nav" type="route_following_controller_node" name="route_following_controller" respawn="true">
    <param name="max_linear" value="$(arg max_linear)"/>
    <param name="law" value="$(arg law)"/>
  </node>
  <node pkg="rosstuhl_nav" type="route_following_server_node" name="route_following_server" respawn="true">
    <param name="require_autonomous_mode" value="$(arg require_autonomous_mode)"/>
  </node>
</launch>
