<launch>
  <!-- Fetch a can from the refrigerator and put it on the table (paper section V-B).
       sim:=true runs it in the package's simulated home; sim:=false drives a real robot whose
       move_base, camera and manipulation service are named by the arguments below. -->
  <arg name="sim" default="true"/>
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml" doc="annotated world (the map's start)"/>
  <arg name="real_world" default="$(arg world)" doc="(sim) the world the simulator renders, e.g. a rearranged one"/>
  <arg name="robot" default="pr2" doc="robot profile: pr2, hrp2 or a profile YAML"/>
  <arg name="model" default="$(find semantic_map_navigation)/models/compact_rgbd_room73b2.pt"
       doc="the FCN (an RGB-D one subscribes to the depth topic below; models/compact_room73b2.pt takes colour only)"/>
  <arg name="mode" default="semantic" doc="semantic | geometric (the baseline: annotated world taken as true)"/>
  <arg name="labels" default="model" doc="model (the FCN) | truth (the simulator's labels, an oracle)"/>
  <arg name="proba_threshold" default="0.0"/>
  <arg name="domain" default="$(find semantic_map_navigation)/config/tasks/fetch_can_domain.pddl"/>
  <arg name="problem" default="$(find semantic_map_navigation)/config/tasks/fetch_can_problem.pddl"/>
  <arg name="task" default="" doc="a JSK roseus task script (solve-*.l, as it is) instead of domain + problem"/>
  <arg name="planner" default="optimal" doc="optimal (Fast Downward A* with LM-cut) | satisficing (lama-first)"/>
  <arg name="graph_cache" default="" doc="JSON of the transition graph; with use_cached_graph it skips planning"/>
  <arg name="use_cached_graph" default="false"/>
  <arg name="graph_dot" default="" doc="write the transition graph as DOT here"/>
  <arg name="graph_png" default="" doc="and as PNG here (Graphviz)"/>
  <arg name="save_map" default="" doc="the updated semantic map is written here when the task ends (default ROS_HOME/semantic_map.yaml)"/>
  <arg name="exit_when_done" default="true"
       doc="the launch ends when the task ends (rosrun semantic_map_navigation fetch_can gives its exit status)"/>
  <arg name="width" default="320"/>
  <arg name="height" default="240"/>
  <arg name="real_time_factor" default="1.0" doc="(sim) sim seconds per wall second; 0: as fast as it can"/>
  <arg name="seed" default="0"/>
  <arg name="world_localisation" default="true"
       doc="(sim) a robot without map localisation (the humanoid) corrects map -> odom from its own still depth
            frames, matched to the room's walls and doors; false: its odometry drift shows in full"/>
  <!-- the robot profile's camera.namespace (the profile's only 'namespace:' line) -->
  <arg name="camera_ns" default="$(eval [line.split(':', 1)[1].split('#')[0].strip() for line in open(arg('robot') if arg('robot').endswith('.yaml') else find('semantic_map_navigation') + '/config/robots/' + arg('robot') + '.yaml') if line.strip().startswith('namespace:')][0])"/>
  <arg name="image" default="$(arg camera_ns)/rgb/image_rect_color"/>
  <arg name="cloud" default="$(arg camera_ns)/depth_registered/points"/>
  <arg name="depth" default="$(arg camera_ns)/depth_registered/image_rect"/>
  <arg name="depth_info" default="$(arg camera_ns)/depth_registered/camera_info"/>
  <arg name="move_base" default="move_base"/>
  <arg name="cmd_vel" default="/cmd_vel" doc="base velocity topic for the last stretch to a spot (geometry_msgs/Twist)"/>
  <arg name="manipulation_service" default="$(eval '/sim/manipulate' if arg('sim') else '')"
       doc="the robot's semantic_map_navigation/Manipulate service (no default with sim:=false)"/>
  <arg name="map_frame" default="map"/>
  <arg name="wait_for_inputs" default="$(eval not arg('sim'))"
       doc="start only once TF map -> base, move_base, the camera and the manipulation service are up"/>
  <arg name="wait_timeout" default="120" doc="seconds to wait for them (0: no bound); then the task fails"/>
  <arg name="wait_for_start" default="false" doc="and then wait for a call of /task_executor/start"/>

  <node if="$(eval labels == 'truth' and not sim)" name="labels_truth_needs_sim" pkg="semantic_map_navigation"
        type="launch_refusal" required="true" output="screen">
    <param name="message" value="labels:=truth takes the simulator's true labels; with sim:=false use labels:=model"/>
  </node>

  <include if="$(arg sim)" file="$(find semantic_map_navigation)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="real_world" value="$(arg real_world)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="width" value="$(arg width)"/>
    <arg name="height" value="$(arg height)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="world_localisation" value="$(arg world_localisation)"/>
  </include>

  <group if="$(eval mode == 'semantic')">
    <include if="$(eval labels == 'model')" file="$(find semantic_map_navigation)/launch/segmentation.launch">
      <arg name="input" value="$(arg image)"/>
      <arg name="depth" value="$(arg depth)"/>
      <arg name="camera_info" value="$(arg depth_info)"/>
      <arg name="model_file" value="$(arg model)"/>
      <arg name="proba_threshold" value="$(arg proba_threshold)"/>
    </include>
    <include file="$(find semantic_map_navigation)/launch/localisation.launch">
      <arg name="world" value="$(arg world)"/>
      <arg name="label" value="$(eval '/fcn_object_segmentation/output' if labels == 'model' else '/sim/ground_truth/label')"/>
      <arg name="cloud" value="$(arg cloud)"/>
      <arg name="target_frame_id" value="$(arg map_frame)"/>
    </include>
  </group>

  <node name="semantic_map" pkg="semantic_map_navigation" type="semantic_map_node" output="screen">
    <remap from="~input" to="/object_localiser/output/objects"/>
    <remap from="~input/depth" to="$(arg depth)"/>
    <remap from="~input/camera_info" to="$(arg depth_info)"/>
    <param name="world" value="$(arg world)"/>
    <param name="frame_id" value="$(arg map_frame)"/>
    <param name="update" value="$(eval mode == 'semantic')"/>
    <param name="save_path" value="$(arg save_map)"/>
  </node>

  <node name="task_executor" pkg="semantic_map_navigation" type="task_executor" output="screen"
        required="$(arg exit_when_done)">
    <param name="world" value="$(arg world)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="domain" value="$(arg domain)"/>
    <param name="problem" value="$(arg problem)"/>
    <param name="task" value="$(arg task)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="graph_cache" value="$(arg graph_cache)"/>
    <param name="use_cached_graph" value="$(arg use_cached_graph)"/>
    <param name="graph_dot" value="$(arg graph_dot)"/>
    <param name="graph_png" value="$(arg graph_png)"/>
    <param name="move_base" value="$(arg move_base)"/>
    <param name="manipulation_service" value="$(arg manipulation_service)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="depth" value="$(arg depth)"/>
    <param name="depth_info" value="$(arg depth_info)"/>
    <param name="cmd_vel" value="$(arg cmd_vel)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="save_map" value="$(arg save_map)"/>
    <param name="wait_for_inputs" value="$(arg wait_for_inputs)"/>
    <param name="wait_timeout" value="$(arg wait_timeout)"/>
    <param name="wait_for_start" value="$(arg wait_for_start)"/>
    <rosparam param="camera_topics" subst_value="true">[$(arg image), $(arg depth)]</rosparam>
  </node>
</launch>
