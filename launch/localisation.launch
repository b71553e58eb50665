<launch>
  <!-- 3-D object localisation (paper Fig. 6): labels + registered cloud -> clusters -> boxes. -->
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml" doc="annotated world: classes and sizes"/>
  <arg name="label" default="/sim/ground_truth/label" doc="label image: the segmentation node's ~output, or the sim's truth"/>
  <arg name="cloud" default="/kinect_head/depth_registered/points"/>
  <arg name="target_frame_id" default="map"/>
  <node name="object_localiser" pkg="semantic_map_navigation" type="object_localiser" output="screen">
    <remap from="~input/label" to="$(arg label)"/>
    <remap from="~input/cloud" to="$(arg cloud)"/>
    <param name="world" value="$(arg world)"/>
    <param name="target_frame_id" value="$(arg target_frame_id)"/>
  </node>
</launch>
