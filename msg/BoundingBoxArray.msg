# Field for field the same as jsk_recognition_msgs/BoundingBoxArray.
Header header
BoundingBox[] boxes
