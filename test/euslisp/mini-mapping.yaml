# Which EusLisp objects are which of the package's classes (first matching rule wins).
classes: [background, refrigerator, table, drawer, door]
rules:
- {contains: refrigerator, class: refrigerator}
- {contains: table, class: table}
spots:
  bin-spot: mini-trash-bin
world:
  symmetric_classes: [table]   # a table looks the same turned 180 deg
  name: mini-room
  robot_start: {position: [0.5, 0.5, 0.0], yaw: 0.0}
