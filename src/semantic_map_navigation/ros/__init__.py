"""The ROS edge: message conversions shared by the nodes in scripts/.  The rest of the package
never imports rospy."""
