<launch>
  <!-- 3-D object localisation (paper Fig. 6): labels + registered cloud -> clusters -> boxes. -->
  <arg name="world" default="$(find semantic_map_navigation)/worlds/room73b2.yaml" doc="annotated world: classes and sizes"/>
  <arg name="label" default="/fcn_object_segmentation/output"
       doc="label image: the segmentation node's ~output (the default), or the sim's truth /sim/ground_truth/label"/>
  <arg name="cloud" default="/kinect_head/depth_registered/points"/>
  <arg name="target_frame_id" default="map"/>
  <arg name="clustering" default="grid" doc="grid (exact, fast) | pcl (full cloud) | open3d: the same partition"/>
  <arg name="box_labels" default="class" doc="~output/boxes labels: class ids, or jsk (the decomposer's cluster index)"/>
  <node name="object_localiser" pkg="semantic_map_navigation" type="object_localiser" output="screen">
    <remap from="~input/label" to="$(arg label)"/>
    <remap from="~input/cloud" to="$(arg cloud)"/>
    <param name="world" value="$(arg world)"/>
    <param name="target_frame_id" value="$(arg target_frame_id)"/>
    <param name="clustering" value="$(arg clustering)"/>
    <param name="box_labels" value="$(arg box_labels)"/>
  </node>
</launch>
