# Field for field the same as jsk_recognition_msgs/ClusterPointIndices.
Header header
pcl_msgs/PointIndices[] cluster_indices
