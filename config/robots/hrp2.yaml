# HRP2-like humanoid with a head Xtion: taller camera, slower walking, odometry only (no map
# localisation: map -> odom stays where it started while walking drift builds up).
name: hrp2
frames:
  map: map
  odom: odom
  base: base_footprint
  base_link: BODY
  head_pan: HEAD_LINK0
  head_tilt: HEAD_LINK1
  camera: xtion_link
  optical: xtion_rgb_optical_frame
links:
  base_link: [0.0, 0.0, 0.75]
  head_pan: [0.03, 0.0, 0.55]
  head_tilt: [0.0, 0.0, 0.08]
  camera: [0.09, 0.0, 0.1]
head:
  command_topic: /head_controller/command
  pan: {joint: HEAD_JOINT0, limits: [-0.79, 0.79], max_velocity: 1.0, initial: 0.0}
  tilt: {joint: HEAD_JOINT1, limits: [-0.52, 0.79], max_velocity: 1.0, initial: 0.3}
camera:
  namespace: /xtion
  width: 640
  height: 480
  fx: 570.3
  fy: 570.3
  min_range: 0.5
  max_range: 4.5
base:
  radius: 0.35
  max_velocity: [0.2, 0.1, 0.3]
  max_acceleration: [0.3, 0.3, 0.6]
localisation:
  enabled: false
  position_stddev: 0.0
  yaw_stddev: 0.0
odometry:
  topic: /odom
  drift_per_metre: 0.04
  yaw_drift_per_radian: 0.03
