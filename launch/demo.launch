<launch>
  <!-- Main demo: the simulated room 73B2; the robot drives to every spot of the annotated world in turn. -->
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml"/>
  <arg name="real_world" default="$(arg world)"/>
  <arg name="robot" default="pr2"/>
  <arg name="rviz" default="false"/>
  <arg name="loop" default="true" doc="keep touring; false stops after one round"/>
  <arg name="width" default="640"/>
  <arg name="height" default="480"/>
  <arg name="camera_rate" default="10.0" doc="camera frames per second of sim time"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second"/>
  <include file="$(find semantic_map_navigation)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="real_world" value="$(arg real_world)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="width" value="$(arg width)"/>
    <arg name="height" value="$(arg height)"/>
    <arg name="camera_rate" value="$(arg camera_rate)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
  <node name="spot_tour" pkg="semantic_map_navigation" type="spot_tour" output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="loop" value="$(arg loop)"/>
  </node>
</launch>
