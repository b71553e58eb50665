<launch>
  <!-- FCN segmentation of the head camera (drop-in for jsk_perception's fcn_object_segmentation.py). -->
  <arg name="input" default="/kinect_head/rgb/image_rect_color"/>
  <!-- Used only by an RGB-D model (its checkpoint says so); an RGB model never subscribes to them. -->
  <arg name="depth" default="/kinect_head/depth_registered/image_rect"/>
  <arg name="camera_info" default="/kinect_head/depth_registered/camera_info"/>
  <arg name="floor_frame" default="base_footprint" doc="z = 0 is the floor (RGB-D models' heights)"/>
  <arg name="model_file" default="$(find semantic_map_navigation)/models/compact_room73b2.pt"/>
  <arg name="gpu" default="-1"/>
  <arg name="scale" default="1.0"/>
  <arg name="proba_threshold" default="0.0"/>
  <node name="fcn_object_segmentation" pkg="semantic_map_navigation" type="fcn_object_segmentation" output="screen">
    <remap from="~input" to="$(arg input)"/>
    <remap from="~input/depth" to="$(arg depth)"/>
    <remap from="~input/camera_info" to="$(arg camera_info)"/>
    <param name="floor_frame" value="$(arg floor_frame)"/>
    <param name="model_file" value="$(arg model_file)"/>
    <param name="gpu" value="$(arg gpu)"/>
    <param name="scale" value="$(arg scale)"/>
    <param name="proba_threshold" value="$(arg proba_threshold)"/>
    <rosparam param="target_names">[background, refrigerator, table, drawer, door]</rosparam>
  </node>
</launch>
