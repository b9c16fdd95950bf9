<launch>
  <!-- Teach and repeat on the simulated chair (docs/simulation.md): the base system on the
       simulated chair (sim.launch), the route-following system (navigation.launch) and the
       simulated omnidirectional camera, all as on the real chair but for the chair and camera.
       `scripts/run` (rosrun rosstuhl_sim sim_demo) starts it and drives the scenario;
       it can also be started alone and driven by hand or by a remote. -->
  <arg name="storage_root" default=""/>
  <arg name="pipeline_file" default="$(find rosstuhl_nav)/config/pipeline_lbp.yaml"/>
  <arg name="calibration" default="$(find rosstuhl_sim)/config/sim_fisheye.yaml"/>
  <!-- sim_camera's world and appearance: a YAML of its params (world_seed, paths, appearance,
       rate, camera_height), written by sim_demo from the scenario. -->
  <arg name="camera_params" default="$(find rosstuhl_sim)/config/scenarios/default_camera.yaml"/>
  <arg name="chair_seed" default="0" doc="seed of the simulated chair's wheel noise and slip"/>
  <arg name="sim_time" default="false" doc="lockstep simulated time (sim.launch; sim_demo's default)"/>
  <arg name="rate_cap" default="0.0" doc="sim_time: at most this many simulated s per wall s (0: no cap)"/>
  <arg name="answer_latency" default="0.125" doc="sim_time: see sim.launch"/>
  <!-- Overrides of rosstuhl_nav/config/navigation.yaml ("": the file's value; docs/navigation.md);
       sim_demo's law option 'dissertation' sets the dissertation's values. -->
  <arg name="law" default=""/>
  <arg name="subcolumn" default=""/>
  <arg name="off_route" default=""/>
  <arg name="snapshot_turn_deg" default=""/>
  <arg name="max_advance_per_m" default=""/>
  <arg name="gate" default=""/>
  <arg name="settle_count" default=""/>
  <arg name="tau" default=""/>
  <arg name="knowledge_transfer" default=""/>
  <arg name="max_linear" default="" doc="route following's top speed [m/s]"/>

  <include file="$(find rosstuhl_sim)/launch/sim.launch">
    <arg name="seed" value="$(arg chair_seed)"/>
    <arg name="sim_time" value="$(arg sim_time)"/>
    <arg name="rate_cap" value="$(arg rate_cap)"/>
    <arg name="answer_latency" value="$(arg answer_latency)"/>
  </include>
  <include file="$(find rosstuhl_nav)/launch/navigation.launch">
    <arg name="storage_root" value="$(arg storage_root)"/>
    <arg name="pipeline_file" value="$(arg pipeline_file)"/>
    <arg name="law" value="$(arg law)"/>
    <arg name="subcolumn" value="$(arg subcolumn)"/>
    <arg name="off_route" value="$(arg off_route)"/>
    <arg name="snapshot_turn_deg" value="$(arg snapshot_turn_deg)"/>
    <arg name="max_advance_per_m" value="$(arg max_advance_per_m)"/>
    <arg name="gate" value="$(arg gate)"/>
    <arg name="tau" value="$(arg tau)"/>
    <arg name="knowledge_transfer" value="$(arg knowledge_transfer)"/>
    <arg name="max_linear" value="$(arg max_linear)"/>
    <arg name="settle_count" value="$(arg settle_count)"/>
  </include>
  <node pkg="rosstuhl_sim" type="sim_camera_node" name="sim_camera" required="true">
    <param name="calibration" value="$(arg calibration)"/>
    <rosparam command="load" file="$(arg camera_params)"/>
  </node>
</launch>
