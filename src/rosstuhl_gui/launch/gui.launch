<launch>
  <!-- The remotes of ROSStuhl (docs/gui.md): the Kivy touchscreen GUI and the authenticated
       UDP proxy for non-ROS clients.  Start it beside navigation.launch and the base system;
       every name is relative, like theirs. -->
  <arg name="gui" default="true" doc="start the Kivy touchscreen GUI (needs a display)"/>
  <arg name="fullscreen" default="false" doc="the GUI fills the screen (the chair's touchscreen)"/>
  <arg name="proxy" default="true" doc="start the UDP proxy"/>
  <arg name="address" default="127.0.0.1" doc="UDP proxy address; anything but loopback needs key_file"/>
  <arg name="port" default="11530" doc="UDP proxy port (0: a free one, written to udp_proxy/bound_port)"/>
  <arg name="key_file" default="" doc="shared key, chmod 600; empty on loopback: $ROS_HOME/rosstuhl/udp_proxy.key (created)"/>
  <arg name="keepalive_timeout" default="0.15" doc="hold-to-run: silence [s] that stops the chair (clients send every 0.05 s)"/>
  <arg name="rviz" default="false" doc="also open rviz with the route views"/>

  <node if="$(arg proxy)" pkg="rosstuhl_gui" type="udp_proxy_node" name="udp_proxy" respawn="true">
    <param name="address" value="$(arg address)"/>
    <param name="port" value="$(arg port)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <param name="keepalive_timeout" value="$(arg keepalive_timeout)"/>
  </node>
  <node if="$(arg gui)" pkg="rosstuhl_gui" type="gui_node" name="gui" respawn="false">
    <rosparam command="load" file="$(find rosstuhl_gui)/config/gui.yaml"/>
    <param name="fullscreen" value="$(arg fullscreen)"/>
  </node>
  <node pkg="rosstuhl_gui" type="route_views_node" name="route_views" respawn="true"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rosstuhl_gui)/config/rosstuhl.rviz"/>
</launch>
