<launch>
  <!-- The simulated chair's devices only, for rosstuhl_bringup's chair.launch chair:=sim
       (docs/bringup.md): sim_chair on UDP CAN (its URL in sim_chair/peer_url) with the encoder and
       GPS + IMU lines on ptys, and sim_camera, which renders and publishes sensors/omnicamera.
       Everything else is the chair's own stack:
         roslaunch rosstuhl_sim sim_devices.launch
         roslaunch rosstuhl_bringup chair.launch chair:=sim
       The links and the calibration must be the sim profile's serial ports and camera calibration. -->
  <arg name="encoder_link" default="/tmp/rosstuhl_sim_encoders" doc="the sim profile's serial.encoders"/>
  <arg name="gps_imu_link" default="/tmp/rosstuhl_sim_gps_imu" doc="the sim profile's serial.gps_imu"/>
  <arg name="calibration" default="$(find rosstuhl_sim)/config/sim_fisheye.yaml" doc="its camera.calibration"/>
  <arg name="camera_params" default="$(find rosstuhl_sim)/config/scenarios/default_camera.yaml"
       doc="sim_camera's world and appearance (a YAML of its params)"/>
  <arg name="autonomous" default="true" doc="press the horn once at start: the computer drives"/>
  <arg name="seed" default="0" doc="seed of the sim's noise and slip"/>
  <arg name="profile" default="$(find xenocan)/config/xeno.yaml" doc="the Xeno's CAN profile"/>
  <arg name="sim_time" default="false"
       doc="lockstep simulated time (sim.launch): start this launch before chair.launch, which then runs on /clock"/>
  <arg name="camera_required" default="true" doc="false: the camera may stop without ending the launch (preflight_sim.test)"/>

  <param name="/use_sim_time" value="$(arg sim_time)"/>
  <node pkg="rosstuhl_sim" type="sim_chair_node" name="sim_chair" required="true">
    <param name="autonomous_at_start" value="$(arg autonomous)"/>
    <param name="lockstep" value="$(arg sim_time)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="encoder_link" value="$(arg encoder_link)"/>
    <param name="gps_imu_link" value="$(arg gps_imu_link)"/>
    <param name="profile" value="$(arg profile)"/>
  </node>
  <node pkg="rosstuhl_sim" type="sim_camera_node" name="sim_camera" required="$(arg camera_required)">
    <param name="calibration" value="$(arg calibration)"/>
    <rosparam command="load" file="$(arg camera_params)"/>
  </node>
</launch>
