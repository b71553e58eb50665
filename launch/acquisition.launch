<launch>
  <!-- Autonomous dataset acquisition (paper section III): the robot moves around, labels its own
       Kinect frames from the annotated world and keeps still, novel frames.  With sim:=false the
       same graph runs on a real robot: topics, frames and the world are arguments. -->
  <arg name="sim" default="true"/>
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml" doc="annotated world"/>
  <arg name="real_world" default="$(arg world)" doc="(sim) world the simulator renders"/>
  <arg name="robot" default="pr2"/>
  <arg name="save_dir" default="$(env HOME)/.ros/semantic_map_navigation/dataset"/>
  <arg name="duration" default="600" doc="seconds of (sim) time to move around; 0 = until stopped"/>
  <!-- the robot profile's camera.namespace (the profile's only 'namespace:' line) -->
  <arg name="camera_ns" default="$(eval [line.split(':', 1)[1].split('#')[0].strip() for line in open(arg('robot') if arg('robot').endswith('.yaml') else find('semantic_map_navigation') + '/config/robots/' + arg('robot') + '.yaml') if line.strip().startswith('namespace:')][0])"/>
  <arg name="image" default="$(arg camera_ns)/rgb/image_rect_color"/>
  <arg name="cloud" default="$(arg camera_ns)/depth_registered/points"/>
  <arg name="info" default="$(arg camera_ns)/rgb/camera_info"/>
  <arg name="map_frame" default="map"/>
  <arg name="padding_factor" default="1.2"/>
  <arg name="method" default="points" doc="points (points in boxes) | boxes (naive box projection)"/>
  <arg name="filter" default="true" doc="false keeps every frame (for comparison)"/>
  <arg name="filter_preset" default="package"
       doc="package (OR, true angle) | jsk (camera_coords_change_trigger's rule: AND, raw quaternion difference, first frame kept)"/>
  <arg name="rule" default="" doc="or | and: overrides the preset's (package: or)"/>
  <arg name="record_ground_truth" default="$(arg sim)"/>
  <arg name="correct_pose" default="true" doc="match each kept frame's cloud to the world before labelling (a drifting TF pose is corrected)"/>
  <arg name="record_bag" default="false"/>
  <arg name="bag" default="$(arg save_dir).bag"/>
  <arg name="width" default="640"/>
  <arg name="height" default="480"/>
  <arg name="camera_rate" default="10.0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="seed" default="0"/>
  <arg name="moving_around" default="true" doc="false: something else drives the robot"/>
  <arg name="move_base" default="move_base" doc="the move_base action server moving_around drives"/>
  <arg name="wait_timeout" default="120" doc="seconds moving_around waits for TF, move_base and the camera (0: no bound)"/>
  <arg name="wait_for_start" default="false" doc="and then for a call of /moving_around/start"/>
  <arg name="moving_around_required" default="true" doc="false: the launch goes on when the moving around has ended"/>

  <include if="$(arg sim)" file="$(find semantic_map_navigation)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="real_world" value="$(arg real_world)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="width" value="$(arg width)"/>
    <arg name="height" value="$(arg height)"/>
    <arg name="camera_rate" value="$(arg camera_rate)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node name="world_boxes" pkg="semantic_map_navigation" type="world_boxes">
    <param name="world" value="$(arg world)"/>
    <param name="padding_factor" value="$(arg padding_factor)"/>
    <param name="frame_id" value="$(arg map_frame)"/>
  </node>

  <node name="dataset_collector" pkg="semantic_map_navigation" type="dataset_collector" output="screen">
    <remap from="~input/image" to="$(arg image)"/>
    <remap from="~input/cloud" to="$(arg cloud)"/>
    <remap from="~input/info" to="$(arg info)"/>
    <remap from="~input/boxes" to="world_boxes/output"/>
    <remap from="~input/ground_truth" to="/sim/ground_truth/label"/>
    <param name="world" value="$(arg world)"/>
    <param name="save_dir" value="$(arg save_dir)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="method" value="$(arg method)"/>
    <param name="filter" value="$(arg filter)"/>
    <param name="preset" value="$(arg filter_preset)"/>
    <param if="$(eval arg('rule') != '')" name="rule" value="$(arg rule)"/>
    <param name="record_ground_truth" value="$(arg record_ground_truth)"/>
    <param name="correct_pose" value="$(arg correct_pose)"/>
    <param name="robot" value="$(arg robot)"/>
  </node>

  <node if="$(arg moving_around)" name="moving_around" pkg="semantic_map_navigation" type="moving_around"
        output="screen" required="$(arg moving_around_required)">
    <param name="world" value="$(arg world)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="move_base" value="$(arg move_base)"/>
    <param name="wait_timeout" value="$(arg wait_timeout)"/>
    <param name="wait_for_start" value="$(arg wait_for_start)"/>
    <rosparam param="camera_topics" subst_value="true">[$(arg image), $(arg cloud), $(arg info)]</rosparam>
  </node>

  <node if="$(arg record_bag)" name="record" pkg="rosbag" type="record"
        args="-O $(arg bag) /tf /tf_static $(arg image) $(arg info) $(arg camera_ns)/depth_registered/image_rect
              $(arg camera_ns)/depth_registered/camera_info /sim/ground_truth/label"/>
</launch>
