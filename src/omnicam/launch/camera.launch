<launch>
  <!-- An omnidirectional camera with its calibration, in sensors/omnicamera
       (docs/architecture.md).  Playback: source:=folder path:=DIR (or video). -->
  <arg name="source" default="v4l2"/>
  <arg name="device" default="/dev/video0"/>
  <arg name="preset" default="kodak_sp360"/>
  <arg name="path" default=""/>
  <arg name="loop" default="false"/>
  <arg name="calibration"/>
  <group ns="sensors/omnicamera">
    <node pkg="omnicam" type="camera_node" name="camera" required="true">
      <param name="source" value="$(arg source)"/>
      <param name="device" value="$(arg device)"/>
      <param name="preset" value="$(arg preset)"/>
      <param name="path" value="$(arg path)"/>
      <param name="loop" value="$(arg loop)"/>
    </node>
    <node pkg="omnicam" type="omnicam_info_publisher_node" name="omnicam_info_publisher" required="true">
      <param name="calibration" value="$(arg calibration)"/>
    </node>
  </group>
</launch>
