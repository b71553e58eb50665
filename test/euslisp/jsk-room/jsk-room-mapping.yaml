# The jsk-room fixture's EusLisp names -> the package's classes, its spots' owners, the robot's start.
classes: [background, refrigerator, table, drawer, door]
rules:
- {contains: fridge, class: refrigerator}
- {contains: jsk-room-table, class: table}
spots:
  fridge-front-spot: jsk-room-fridge
  /eng2/7f/jsk-room-fridge-front: jsk-room-fridge
  table-front-spot: jsk-room-table
world:
  symmetric_classes: [table]   # a table looks the same turned 180 deg
  name: jsk-room
  frame_id: map
  robot_start: init-spot
