# PR2 with a head-mounted Kinect, localised in the map (amcl-like error).  Frame and topic names as on
# JSK's PR2; every PR2-specific name lives in this file.
name: pr2
frames:
  map: map
  odom: odom_combined
  base: base_footprint
  base_link: base_link
  head_pan: head_pan_link
  head_tilt: head_tilt_link
  camera: head_mount_kinect_rgb_link
  optical: head_mount_kinect_rgb_optical_frame
links:                       # translations (m) of each link in its parent, at zero joint angles
  base_link: [0.0, 0.0, 0.051]
  head_pan: [-0.067, 0.0, 1.162]      # turns about its z by the pan joint
  head_tilt: [0.068, 0.0, 0.0]        # turns about its y by the tilt joint (positive looks down)
  camera: [0.12, 0.02, 0.16]
head:
  command_topic: /head_traj_controller/command
  pan: {joint: head_pan_joint, limits: [-2.857, 2.857], max_velocity: 1.5, initial: 0.0}
  tilt: {joint: head_tilt_joint, limits: [-0.37, 1.29], max_velocity: 1.0, initial: 0.35}
camera:
  namespace: /kinect_head
  width: 640
  height: 480
  fx: 525.0
  fy: 525.0
  min_range: 0.5
  max_range: 4.5
base:
  radius: 0.33               # m, circle around the footprint used for collision and planning
  max_velocity: [0.5, 0.5, 1.0]        # vx, vy (m/s), wz (rad/s)
  max_acceleration: [0.6, 0.6, 1.5]
localisation:
  enabled: true              # map -> odom corrects drift, leaving this error
  position_stddev: 0.02
  yaw_stddev: 0.01
odometry:
  topic: /base_odometry/odom
  drift_per_metre: 0.01      # stddev of position error per metre driven
  yaw_drift_per_radian: 0.01
