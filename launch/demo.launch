<launch>
  <!-- Main demo: the simulated room 73B2; the robot drives to every spot of the annotated world in turn. -->
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml"/>
  <arg name="real_world" default="$(arg world)"/>
  <arg name="robot" default="pr2"/>
  <arg name="rviz" default="false"/>
  <arg name="loop" default="true" doc="keep touring; false stops after one round"/>
  <include file="$(find semantic_map_navigation)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="real_world" value="$(arg real_world)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
  <node name="spot_tour" pkg="semantic_map_navigation" type="spot_tour" output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="loop" value="$(arg loop)"/>
  </node>
</launch>
