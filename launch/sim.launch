<launch>
  <!-- The simulated home: a robot with a head camera in a real world that may differ from the
       annotated world the robot believes in. -->
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml"
       doc="annotated world (the robot's belief)"/>
  <arg name="real_world" default="$(arg world)" doc="world the simulator renders"/>
  <arg name="robot" default="pr2" doc="robot profile: pr2, hrp2 or a path to a profile YAML"/>
  <arg name="width" default="640"/>
  <arg name="height" default="480"/>
  <arg name="camera_rate" default="10.0" doc="camera frames per second of sim time"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second; 0 runs as fast as it can"/>
  <arg name="seed" default="0"/>
  <arg name="noise" default="true" doc="false turns off every deliberate imperfection at once"/>
  <arg name="depth_noise" default="$(arg noise)"/>
  <arg name="color_noise" default="$(eval 2.0 if noise else 0.0)" doc="std of the colour noise (8-bit units)"/>
  <arg name="motion_blur" default="$(arg noise)"/>
  <arg name="light_variation" default="$(arg noise)"/>
  <arg name="odometry_drift" default="$(arg noise)"/>
  <arg name="localisation_error" default="$(arg noise)"/>
  <arg name="stamp_jitter" default="$(eval 0.004 if noise else 0.0)" doc="s of random offset of the depth stamp"/>
  <arg name="world_localisation" default="false"
       doc="a robot without map localisation (the humanoid) corrects map -> odom from its own still depth frames,
            matched to the room's walls and doors"/>
  <arg name="rviz" default="false" doc="rviz with config/sim.rviz: the room, the robot, TF, the map, the cloud, the image"/>
  <arg name="robot_state_publisher" default="true"
       doc="the robot's URDF (scripts/robot_urdf, from its profile) as robot_description, and robot_state_publisher
            making the head's TF from /joint_states; false: the simulator publishes that TF itself"/>

  <param name="/use_sim_time" value="true"/>
  <node name="sim" pkg="semantic_map_navigation" type="sim_node" output="screen" required="true">
    <param name="world" value="$(arg real_world)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="width" value="$(arg width)"/>
    <param name="height" value="$(arg height)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="depth_noise" value="$(arg depth_noise)"/>
    <param name="color_noise" value="$(arg color_noise)"/>
    <param name="motion_blur" value="$(arg motion_blur)"/>
    <param name="light_variation" value="$(arg light_variation)"/>
    <param name="odometry_drift" value="$(arg odometry_drift)"/>
    <param name="localisation_error" value="$(arg localisation_error)"/>
    <param name="stamp_jitter" value="$(arg stamp_jitter)"/>
    <param name="world_localisation" value="$(arg world_localisation)"/>
    <param name="publish_head_tf" value="$(eval not robot_state_publisher)"/>
  </node>
  <group if="$(arg robot_state_publisher)">
    <param name="robot_description" command="$(find semantic_map_navigation)/scripts/robot_urdf $(arg robot)"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  </group>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find semantic_map_navigation)/config/sim.rviz"/>
</launch>
