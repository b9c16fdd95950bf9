<launch>
  <!-- The base system on the simulated chair (docs/base.md): sim_chair on UDP CAN and a pty,
       xeno_interface, wheel_odometry, gps_imu (on the sim's second pty), stop_multiplexer, velocity_controller.
       Drive it with geometry_msgs/Twist on cmd_vel, e.g. `rosrun rosstuhl_base teleop_key_node`. -->
  <arg name="autonomous" default="true" doc="press the horn once at start: the computer drives"/>
  <arg name="gear" default="1" doc="the sim's gear at power-on (autonomous mode holds gear 2)"/>
  <arg name="seed" default="0" doc="seed of the sim's noise and slip"/>
  <arg name="encoder_garbage_period" default="0.0" doc="line noise on the encoder pty every ... s (0: none)"/>
  <arg name="encoder_link" default="/tmp/rosstuhl_sim_encoders_$(anon sim)" doc="symlink to the sim's encoder pty"/>
  <arg name="gps_imu_link" default="/tmp/rosstuhl_sim_gps_imu_$(anon sim)" doc="symlink to the sim's GPS + IMU pty"/>
  <arg name="velocity_controller" default="true" doc="start velocity_controller (tests start their own)"/>
  <arg name="xeno_interface" default="true" doc="start xeno_interface (the safety trials start their own)"/>
  <arg name="profile" default="$(find xenocan)/config/xeno.yaml" doc="chair profile (CAN ids, layouts, timings)"/>
  <arg name="motor_gain" default="1.0" doc="wheel speed per commanded speed (another chair's motors, base tuning)"/>
  <arg name="motor_time_constant" default="0.0" doc="first-order lag of each wheel [s] (0: none)"/>
  <arg name="asymmetry" default="0.0" doc="left wheel gain x (1 + a), right x (1 - a)"/>
  <arg name="sim_time" default="false"
       doc="lockstep simulated time: sim_chair publishes /clock, every node on /use_sim_time (docs/simulation.md)"/>
  <arg name="rate_cap" default="0.0" doc="sim_time: at most this many simulated s per wall s (0: no cap)"/>
  <arg name="answer_latency" default="0.125"
       doc="sim_time: the chain's answer to a frame is awaited this long [simulated s] after its stamp"/>

  <param name="/use_sim_time" value="$(arg sim_time)"/>

  <node pkg="rosstuhl_sim" type="sim_chair_node" name="sim_chair" required="true">
    <param name="autonomous_at_start" value="$(arg autonomous)"/>
    <param name="gear" value="$(arg gear)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="encoder_garbage_period" value="$(arg encoder_garbage_period)"/>
    <param name="encoder_link" value="$(arg encoder_link)"/>
    <param name="gps_imu_link" value="$(arg gps_imu_link)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="motor_gain" value="$(arg motor_gain)"/>
    <param name="motor_time_constant" value="$(arg motor_time_constant)"/>
    <param name="asymmetry" value="$(arg asymmetry)"/>
    <param name="lockstep" value="$(arg sim_time)"/>
    <param name="rate_cap" value="$(arg rate_cap)"/>
    <param name="answer_latency" value="$(arg answer_latency)"/>
  </node>
  <!-- The sim binds a free UDP port; xeno_interface reads where from sim_chair/peer_url. -->
  <node if="$(arg xeno_interface)" pkg="rosstuhl_base" type="xeno_interface_node" name="xeno_interface">
    <param name="transport_param" value="sim_chair/peer_url"/>
    <param name="profile" value="$(arg profile)"/>
  </node>
  <node pkg="rosstuhl_base" type="wheel_odometry_node" name="wheel_odometry">
    <param name="port" value="$(arg encoder_link)"/>
    <param name="reconnect_s" value="0.2"/>
  </node>
  <node pkg="rosstuhl_base" type="gps_imu_node" name="gps_imu">
    <param name="port" value="$(arg gps_imu_link)"/>
    <param name="reconnect_s" value="0.2"/>
  </node>
  <node pkg="rosstuhl_base" type="stop_multiplexer_node" name="stop_multiplexer"/>
  <node if="$(arg velocity_controller)" pkg="rosstuhl_base" type="velocity_controller_node"
        name="velocity_controller"/>
</launch>
