<launch>
  <!-- The route-following system of ROSStuhl (dissertation 3.2): storage and recorder,
       indexer, planner, image aligner, localizer, controller and the FollowRoute server.
       Every name is relative: push the whole system into a namespace with <group ns>.
       Every node's parameters come from params_file (one section per node, the defaults
       of each node's parameter dataclass; docs/navigation.md lists them all); the
       arguments below override single values, "" (the default) keeps the file's. -->
  <arg name="params_file" default="$(find rosstuhl_nav)/config/navigation.yaml"/>
  <!-- A YAML file with `pipeline:` (Figure 3.11 list) and `idf:` (ssd, sad, pld). -->
  <arg name="pipeline_file" default="$(find rosstuhl_nav)/config/pipeline_lbp.yaml"/>
  <!-- Where the memories live (recorder, indexer, aligner, localizer); "": the file's ($ROS_HOME/rosstuhl). -->
  <arg name="storage_root" default=""/>
  <arg name="snapshot_distance" default="" doc="[m]"/>
  <arg name="snapshot_turn_deg" default="" doc="[deg] also a snapshot after this much turning; inf: by distance only (the dissertation's filter)"/>
  <arg name="calibrate_tau" default="" doc="the recorder calibrates each new memory's tau (tau = tau_margin x its r@p1 threshold)"/>
  <arg name="tau_margin" default=""/>
  <arg name="half_window" default="" doc="snapshots each side of the hypothesis (aligner and localizer)"/>
  <arg name="threads" default="" doc="VCA threads; 0: all cores"/>
  <arg name="subcolumn" default="" doc="sub-column headings"/>
  <arg name="off_route" default="" doc="off-route direction Tx per snapshot"/>
  <arg name="min_travel" default="" doc="[m]"/>
  <arg name="tau" default="" doc="one failure threshold for every memory; inf: not set (each memory's own)"/>
  <arg name="tau_file" default="" doc="a tau file of `omnicam evaluate calibrate`: one tau for every memory"/>
  <arg name="memory_tau" default="" doc="false: no failure detection unless tau, tau_file or cascade_file is set"/>
  <arg name="cascade_file" default="" doc="a runtime cascade (TVCC, 4.2) of `omnicam evaluate cascade` (aligner and localizer)"/>
  <arg name="knowledge_transfer" default="" doc="false: snapshots of another camera are compared as the pipeline gives them"/>
  <arg name="failure_time" default="" doc="[s]"/>
  <arg name="relocalize" default=""/>
  <arg name="max_advance_per_m" default="" doc="the hypothesis' advance bound; inf: none"/>
  <arg name="gate" default="" doc="[m] odometry gate half-width; inf: off"/>
  <arg name="gate_per_m" default="" doc="[m/m] its growth per metre driven since the hypothesis last changed"/>
  <arg name="law" default="" doc="converging (heading + off-route correction), feedforward (converging + the taught turn rate) or heading (the dissertation's)"/>
  <arg name="max_linear" default="" doc="[m/s] top speed"/>
  <arg name="require_autonomous_mode" default=""/>
  <arg name="settle_count" default="" doc="hypotheses in a row on the last snapshot before success"/>

  <rosparam command="load" file="$(arg params_file)"/>
  <rosparam command="load" file="$(arg pipeline_file)" ns="visual_navigation"/>

  <node pkg="rosstuhl_nav" type="recorder_node" name="recorder" respawn="true">
    <param if="$(eval arg('storage_root') != '')" name="storage_root" value="$(arg storage_root)"/>
    <param if="$(eval arg('snapshot_distance') != '')" name="snapshot_distance" type="double" value="$(arg snapshot_distance)"/>
    <param if="$(eval arg('snapshot_turn_deg') != '')" name="snapshot_turn_deg" type="double" value="$(arg snapshot_turn_deg)"/>
    <param if="$(eval arg('calibrate_tau') != '')" name="calibrate_tau" value="$(arg calibrate_tau)"/>
    <param if="$(eval arg('tau_margin') != '')" name="tau_margin" type="double" value="$(arg tau_margin)"/>
  </node>
  <node pkg="rosstuhl_nav" type="indexer_node" name="indexer" respawn="true">
    <param if="$(eval arg('storage_root') != '')" name="storage_root" value="$(arg storage_root)"/>
  </node>
  <node pkg="rosstuhl_nav" type="planner_node" name="planner" respawn="true"/>
  <node pkg="rosstuhl_nav" type="image_aligner_node" name="image_aligner" respawn="true">
    <param if="$(eval arg('storage_root') != '')" name="storage_root" value="$(arg storage_root)"/>
    <param if="$(eval arg('half_window') != '')" name="half_window" value="$(arg half_window)"/>
    <param if="$(eval arg('threads') != '')" name="threads" value="$(arg threads)"/>
    <param if="$(eval arg('subcolumn') != '')" name="subcolumn" value="$(arg subcolumn)"/>
    <param if="$(eval arg('off_route') != '')" name="off_route" value="$(arg off_route)"/>
    <param if="$(eval arg('cascade_file') != '')" name="cascade_file" value="$(arg cascade_file)"/>
    <param if="$(eval arg('knowledge_transfer') != '')" name="knowledge_transfer" value="$(arg knowledge_transfer)"/>
  </node>
  <node pkg="rosstuhl_nav" type="localizer_node" name="localizer" respawn="true">
    <param if="$(eval arg('half_window') != '')" name="half_window" value="$(arg half_window)"/>
    <param if="$(eval arg('min_travel') != '')" name="min_travel" type="double" value="$(arg min_travel)"/>
    <param if="$(eval arg('tau') != '')" name="tau" type="double" value="$(arg tau)"/>
    <param if="$(eval arg('tau_file') != '')" name="tau_file" value="$(arg tau_file)"/>
    <param if="$(eval arg('memory_tau') != '')" name="memory_tau" value="$(arg memory_tau)"/>
    <param if="$(eval arg('cascade_file') != '')" name="cascade_file" value="$(arg cascade_file)"/>
    <param if="$(eval arg('failure_time') != '')" name="failure_time" type="double" value="$(arg failure_time)"/>
    <param if="$(eval arg('relocalize') != '')" name="relocalize" value="$(arg relocalize)"/>
    <param if="$(eval arg('max_advance_per_m') != '')" name="max_advance_per_m" type="double" value="$(arg max_advance_per_m)"/>
    <param if="$(eval arg('gate') != '')" name="gate" type="double" value="$(arg gate)"/>
    <param if="$(eval arg('gate_per_m') != '')" name="gate_per_m" type="double" value="$(arg gate_per_m)"/>
  </node>
  <node pkg="rosstuhl_nav" type="route_following_controller_node" name="route_following_controller" respawn="true">
    <param if="$(eval arg('law') != '')" name="law" value="$(arg law)"/>
    <param if="$(eval arg('max_linear') != '')" name="max_linear" type="double" value="$(arg max_linear)"/>
  </node>
  <node pkg="rosstuhl_nav" type="route_following_server_node" name="route_following_server" respawn="true">
    <param if="$(eval arg('require_autonomous_mode') != '')" name="require_autonomous_mode" value="$(arg require_autonomous_mode)"/>
    <param if="$(eval arg('settle_count') != '')" name="settle_count" value="$(arg settle_count)"/>
  </node>
</launch>
