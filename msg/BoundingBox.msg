# Field for field the same as jsk_recognition_msgs/BoundingBox.
# pose is the box centre; dimensions are full edge lengths (m) along the pose's axes.
Header header
geometry_msgs/Pose pose
geometry_msgs/Vector3 dimensions
float32 value
uint32 label
