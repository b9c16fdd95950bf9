<launch>
  <!-- The base system on the real Xeno chair (docs/base.md): SocketCAN and the encoder serial port.
       Bring the bus up first: ip link set can0 up type can bitrate 250000 -->
  <arg name="can" default="socketcan://can0" doc="xenocan transport URL"/>
  <arg name="encoder_port" default="/dev/ttyUSB0" doc="encoder microcontroller, 115200 baud"/>
  <arg name="profile" default="$(find xenocan)/config/xeno.yaml" doc="chair profile (CAN ids, layouts, timings)"/>
  <arg name="required_stops" default="[]" doc="stop sources that hold the chair until heard, e.g. [emergency_button]"/>

  <node pkg="rosstuhl_base" type="xeno_interface_node" name="xeno_interface" respawn="true">
    <param name="transport" value="$(arg can)"/>
    <param name="profile" value="$(arg profile)"/>
  </node>
  <node pkg="rosstuhl_base" type="wheel_odometry_node" name="wheel_odometry" respawn="true">
    <param name="port" value="$(arg encoder_port)"/>
    <param name="baud" value="115200"/>
  </node>
  <node pkg="rosstuhl_base" type="stop_multiplexer_node" name="stop_multiplexer" respawn="true">
    <rosparam param="required" subst_value="true">$(arg required_stops)</rosparam>
  </node>
  <node pkg="rosstuhl_base" type="velocity_controller_node" name="velocity_controller" respawn="true"/>
</launch>
