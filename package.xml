<?xml version="1.0"?>
<package format="3">
  <name>semantic_map_navigation</name>
  <version>0.1.0</version>
  <description>
    Transformable semantic-map navigation: a home robot labels its own Kinect frames from an
    annotated world, learns FCN segmentation from them, localises objects in 3-D and keeps a
    semantic map that task plans navigate by, so tasks keep working after furniture moves.
    Ships a simulated home (room 73B2) with PR2-like and HRP2-like robots and a Kinect.
  </description>
  <maintainer email="semantic-map-navigation@example.org">semantic_map_navigation maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>roslaunch</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>pcl_msgs</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>tf2_geometry_msgs</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pcl</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- irteusgl: the EusLisp scene reader's real-EusLisp back-end -->
  <exec_depend>jskeus</exec_depend>
  <!-- dot: task_graph's PNG -->
  <exec_depend>graphviz</exec_depend>
  <!-- X11's rgb.txt (Debian package x11-common): EusLisp's colour names, for the Python scene reader -->
  <exec_depend>x11-common</exec_depend>
  <!-- the robot's URDF published from /joint_states, and the tools to look at it all -->
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>tf2_tools</exec_depend>
  <exec_depend>image_view</exec_depend>
  <!-- pip-only (no Debian package): installed into the venv by setup.sh from config/pip-requirements.txt -->
  <exec_depend>python3-open3d-pip</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-unified-planning-pip</exec_depend>
  <exec_depend>python3-up-fast-downward-pip</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- rviz started headless in test/rviz_config.test -->
  <test_depend>xvfb</test_depend>
</package>
