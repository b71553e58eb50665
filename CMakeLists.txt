cmake_minimum_required(VERSION 3.10)
project(semantic_map_navigation)

find_package(catkin REQUIRED COMPONENTS
  message_generation
  std_msgs
  geometry_msgs
  pcl_msgs
  roslaunch
)

catkin_python_setup()

add_message_files(
  FILES
  BoundingBox.msg
  BoundingBoxArray.msg
  ClusterPointIndices.msg
)
add_service_files(
  FILES
  AdjustObject.srv
  GetObjectPose.srv
  GetSpotPose.srv
  ListObjects.srv
  Manipulate.srv
  SaveMap.srv
)
generate_messages(DEPENDENCIES std_msgs geometry_msgs pcl_msgs)

# The workspace's setup puts the package's venv (beside its real sources, which this workspace may
# reach through links) first on PATH: sourcing devel/setup.bash is then enough to run every node.
get_filename_component(SMN_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/package.xml" REALPATH)
get_filename_component(SMN_SOURCE_DIR "${SMN_SOURCE_DIR}" DIRECTORY)
set(SMN_VENV "${SMN_SOURCE_DIR}/.venv")
catkin_add_env_hooks(50.semantic_map_navigation_venv SHELLS sh DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/env-hooks")

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs pcl_msgs)

# Install space: the nodes and tools as they are (their `#!/usr/bin/env python3` finds the package's
# venv through the environment hook, which installs too), and the data they find through the
# package's share directory (package_paths.py).
file(GLOB node_scripts "${CMAKE_CURRENT_SOURCE_DIR}/scripts/*")
install(PROGRAMS ${node_scripts} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config worlds models euslisp_compat DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
        PATTERN "__pycache__" EXCLUDE)

file(GLOB launch_files "${CMAKE_CURRENT_SOURCE_DIR}/launch/*.launch")
foreach(launch_file ${launch_files})
  roslaunch_add_file_check(${launch_file})
endforeach()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB rostest_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/test/*.test")
  foreach(rostest_file ${rostest_files})
    add_rostest(${rostest_file})
  endforeach()
endif()
