<launch>
  <!-- One round of the closed loop (paper Fig. 1) on the robot, or in the simulator: the semantic map
       saved at the end of a task in this layout labels the frames the robot takes while it moves
       around; when the moving around has ended, the current model is fine-tuned on the old frames
       plus these and the next model is written (atomically).  The launch ends with the training.
       In the simulator, closed_loop_round given the layout does the same many times faster, in
       process. -->
  <arg name="map" default="$(env HOME)/.ros/semantic_map.yaml" doc="the semantic map saved at the end of the task (fetch_can's save_map)"/>
  <arg name="model" default="$(find semantic_map_navigation)/models/compact_room73b2.pt" doc="the current model"/>
  <arg name="work" default="$(env HOME)/.ros/semantic_map_navigation/round" doc="the round's directory (frames/, training/)"/>
  <arg name="output" default="$(arg work)/next.pt" doc="the next model"/>
  <arg name="old" default="" doc="space-separated dataset directories: the first training's and earlier rounds' frames"/>
  <arg name="sim" default="true"/>
  <arg name="layout" default="$(arg map)" doc="(sim) the world the simulator renders: the layout the robot is in"/>
  <arg name="robot" default="pr2"/>
  <arg name="duration" default="300" doc="seconds of moving around"/>
  <arg name="iterations" default="1000" doc="fine-tuning iterations"/>
  <arg name="width" default="320"/>
  <arg name="height" default="240"/>
  <arg name="real_time_factor" default="1.0" doc="(sim)"/>
  <arg name="move_base" default="move_base"/>
  <arg name="calibrate" default="false" doc="fit the next model's class offsets on the round's frames (calibrate_fcn)"/>
  <arg name="min_label_recall" default="0.1" doc="ignore a class's labels for the round when the current model calls fewer than this share of them by it (0: off; closed_loop_round's default)"/>
  <arg name="doubt_probability" default="0.05" doc="ignore a doubted class also where the current model gives it at least this probability (above 1: only where it calls it; closed_loop_round's default)"/>
  <arg name="min_map_agreement" default="0.5" doc="keep the current model when it agrees with the map's labels left after vetting by a mean IU under this: the map is wrong as a whole (0: off; closed_loop_round's default)"/>
  <arg name="hold_out_every" default="3" doc="judge a fine-tune without every this-many-th place's frames on them, and keep the current model unless it gains there (0: off; closed_loop_round's default)"/>
  <arg name="hold_out_tolerance" default="0.03" doc="keep a fine-tune that loses up to this mean IU on the held-out places (0: it must gain there; closed_loop_round's default)"/>
  <arg name="average_decay" default="0" doc="keep each fine-tune's moving average of the weights at this decay per iteration (0: off; closed_loop_round's default)"/>
  <arg name="fine_tunes" default="1" doc="run each fine-tune this many times with successive seeds and average their weights into the next model (closed_loop_round's default)"/>

  <include file="$(find semantic_map_navigation)/launch/acquisition.launch">
    <arg name="sim" value="$(arg sim)"/>
    <arg name="world" value="$(arg map)"/>
    <arg name="real_world" value="$(arg layout)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="save_dir" value="$(arg work)/frames"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="width" value="$(arg width)"/>
    <arg name="height" value="$(arg height)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="move_base" value="$(arg move_base)"/>
    <arg name="moving_around_required" value="false"/>
  </include>

  <node name="closed_loop_round" pkg="semantic_map_navigation" type="closed_loop_round" required="true" output="screen"
        args="--map $(arg map) --frames $(arg work)/frames --after-node /moving_around --robot $(arg robot)
              --model $(arg model) --old $(arg old) --work $(arg work) --output $(arg output) --iterations $(arg iterations)
              --calibrate $(arg calibrate) --min-label-recall $(arg min_label_recall)
              --doubt-probability $(arg doubt_probability) --min-map-agreement $(arg min_map_agreement)
              --hold-out-every $(arg hold_out_every) --hold-out-tolerance $(arg hold_out_tolerance)
              --average-decay $(arg average_decay) --fine-tunes $(arg fine_tunes)"/>
</launch>
