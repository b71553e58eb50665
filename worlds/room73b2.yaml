# JSK room 73B2 as in 2016: annotated-world format 1 (schema: worlds/README.md).
# Poses from the 2016 EusLisp scene (mm -> m); object extents as the EusLisp models give them.
format_version: 1
name: room73b2
frame_id: map
classes: [background, refrigerator, table, drawer, door]
# classes that look the same turned by 180 deg (their yaw is known modulo pi)
symmetric_classes: [table]
bounds: {min: [0.0, -1.6], max: [6.1, 3.4]}
robot_start: {position: [1.5, 0.5, 0.0], yaw: 0.0}
objects:
# ---------------------------------------------------------------- structure (no class, fixed)
- name: floor
  class: null
  pose: {position: [0.0, 0.0, 0.0], yaw: 0.0}
  box: {min: [-0.1, -1.7, -0.02], max: [6.2, 3.5, 0.0]}
  parts:
  - {name: floor, box: {min: [-0.1, -1.7, -0.02], max: [6.2, 3.5, 0.0]},
     appearance: {color: [0.55, 0.56, 0.58], texture: {kind: checker, scale: 0.5, amplitude: 0.06}}}
- name: ceiling
  class: null
  pose: {position: [0.0, 0.0, 0.0], yaw: 0.0}
  box: {min: [-0.1, -1.7, 2.6], max: [6.2, 3.5, 2.65]}
  parts:
  - {name: ceiling, box: {min: [-0.1, -1.7, 2.6], max: [6.2, 3.5, 2.65]},
     appearance: {color: [0.93, 0.93, 0.92]}}
- name: walls
  class: null
  pose: {position: [0.0, 0.0, 0.0], yaw: 0.0}
  box: {min: [-0.1, -1.7, 0.0], max: [6.2, 3.5, 2.6]}
  parts:
  - {name: west-south, box: {min: [-0.1, -1.7, 0.0], max: [0.0, -0.81, 2.6]},
     appearance: {color: [0.88, 0.88, 0.85], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
  - {name: west-north, box: {min: [-0.1, 0.81, 0.0], max: [0.0, 3.5, 2.6]},
     appearance: {color: [0.88, 0.88, 0.85], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
  - {name: west-lintel, box: {min: [-0.1, -0.81, 2.35], max: [0.0, 0.81, 2.6]},
     appearance: {color: [0.88, 0.88, 0.85], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
  - {name: east, box: {min: [6.1, -1.7, 0.0], max: [6.2, 3.5, 2.6]},
     appearance: {color: [0.86, 0.87, 0.86], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
  - {name: north, box: {min: [-0.1, 3.4, 0.0], max: [6.2, 3.5, 2.6]},
     appearance: {color: [0.87, 0.86, 0.83], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
  - {name: south, box: {min: [-0.1, -1.7, 0.0], max: [6.2, -1.6, 2.6]},
     appearance: {color: [0.87, 0.87, 0.85], texture: {kind: noise, scale: 0.3, amplitude: 0.04}}}
# ---------------------------------------------------------------- doors (class door, fixed)
- name: room73b2-door-left
  class: door
  pose: {position: [0.0, 0.405, 0.0], yaw: 0.0}
  box: {min: [-0.04, -0.405, 0.0], max: [0.01, 0.405, 2.35]}
  parts:
  - {name: leaf, box: {min: [-0.04, -0.405, 0.0], max: [0.0, 0.405, 2.35]},
     appearance: {color: [0.86, 0.84, 0.79], texture: {kind: noise, scale: 0.2, amplitude: 0.05}}}
  - {name: handle, box: {min: [0.0, -0.33, 0.95], max: [0.01, -0.25, 1.0]},
     appearance: {color: [0.6, 0.6, 0.6]}}
- name: room73b2-door-right
  class: door
  pose: {position: [0.0, -0.405, 0.0], yaw: 0.0}
  box: {min: [-0.13, -0.405, 0.0], max: [0.09, 0.415, 2.35]}
  parts:
  - {name: leaf, box: {min: [-0.04, -0.405, 0.0], max: [0.0, 0.415, 2.35]},
     appearance: {color: [0.84, 0.83, 0.8], texture: {kind: noise, scale: 0.2, amplitude: 0.05}}}
  - {name: handle-inside, box: {min: [0.0, 0.25, 0.95], max: [0.09, 0.33, 1.0]},
     appearance: {color: [0.6, 0.6, 0.6]}}
  - {name: handle-outside, box: {min: [-0.13, 0.25, 0.95], max: [-0.04, 0.33, 1.0]},
     appearance: {color: [0.6, 0.6, 0.6]}}
# ---------------------------------------------------------------- furniture in the classes
- name: room73b2-hitachi-fiesta-refrigerator
  class: refrigerator
  movable: true
  pose: {position: [5.72, 1.48, 0.0], yaw: 3.141593}
  box: {min: [-0.275, -0.27, 0.0], max: [0.362, 0.27, 1.45]}
  parts:
  - {name: back, box: {min: [-0.275, -0.27, 0.0], max: [-0.245, 0.27, 1.45]},
     appearance: {color: [0.9, 0.91, 0.92], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: side-right, box: {min: [-0.245, -0.27, 0.0], max: [0.3, -0.24, 1.45]},
     appearance: {color: [0.9, 0.91, 0.92], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: side-left, box: {min: [-0.245, 0.24, 0.0], max: [0.3, 0.27, 1.45]},
     appearance: {color: [0.9, 0.91, 0.92], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: bottom, box: {min: [-0.245, -0.24, 0.0], max: [0.3, 0.24, 0.1]},
     appearance: {color: [0.9, 0.91, 0.92], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: top, box: {min: [-0.245, -0.24, 1.42], max: [0.3, 0.24, 1.45]},
     appearance: {color: [0.9, 0.91, 0.92], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: shelf, box: {min: [-0.245, -0.24, 0.8], max: [0.28, 0.24, 0.82]},
     appearance: {color: [0.8, 0.85, 0.88]}}
  - {name: door, box: {min: [0.3, -0.27, 0.02], max: [0.34, 0.27, 1.43]},
     hinge: {position: [0.3, 0.27], angle: 0.0, limits: [0.0, 1.9]},
     appearance: {color: [0.91, 0.91, 0.9], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: handle, box: {min: [0.34, -0.23, 0.75], max: [0.362, -0.2, 1.15]}, attached_to: door,
     appearance: {color: [0.55, 0.55, 0.56]}}
- name: georgia-coffee-can
  class: null
  movable: false
  parent: room73b2-hitachi-fiesta-refrigerator
  pose: {position: [0.12, 0.0, 0.82], yaw: 0.0}
  box: {min: [-0.033, -0.033, 0.0], max: [0.033, 0.033, 0.12]}
  parts:
  - {name: can, box: {min: [-0.033, -0.033, 0.0], max: [0.033, 0.033, 0.12]},
     appearance: {color: [0.55, 0.4, 0.2], texture: {kind: stripes, scale: 0.03, amplitude: 0.3}}}
- name: room73b2-karimoku-table
  class: table
  movable: true
  pose: {position: [3.1, 1.6, 0.0], yaw: 0.0}
  box: {min: [-0.4, -0.625, 0.0], max: [0.4, 0.625, 0.7]}
  parts:
  - {name: top, box: {min: [-0.4, -0.625, 0.67], max: [0.4, 0.625, 0.7]},
     appearance: {color: [0.62, 0.45, 0.28], texture: {kind: wood, scale: 0.04, amplitude: 0.25}}}
  - {name: leg-1, box: {min: [-0.37, -0.595, 0.0], max: [-0.32, -0.545, 0.67]},
     appearance: {color: [0.58, 0.42, 0.26], texture: {kind: wood, scale: 0.04, amplitude: 0.2}}}
  - {name: leg-2, box: {min: [0.32, -0.595, 0.0], max: [0.37, -0.545, 0.67]},
     appearance: {color: [0.58, 0.42, 0.26], texture: {kind: wood, scale: 0.04, amplitude: 0.2}}}
  - {name: leg-3, box: {min: [-0.37, 0.545, 0.0], max: [-0.32, 0.595, 0.67]},
     appearance: {color: [0.58, 0.42, 0.26], texture: {kind: wood, scale: 0.04, amplitude: 0.2}}}
  - {name: leg-4, box: {min: [0.32, 0.545, 0.0], max: [0.37, 0.595, 0.67]},
     appearance: {color: [0.58, 0.42, 0.26], texture: {kind: wood, scale: 0.04, amplitude: 0.2}}}
- name: room73b2-hrp2-parts-drawer
  class: drawer
  movable: true
  pose: {position: [5.72, 2.45, 0.0], yaw: 3.141593}
  box: {min: [-0.21, -0.4, 0.0], max: [0.238, 0.4, 1.13]}
  parts:
  - {name: body, box: {min: [-0.21, -0.4, 0.0], max: [0.22, 0.4, 1.13]},
     appearance: {color: [0.66, 0.5, 0.32], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: handle-1, box: {min: [0.22, -0.1, 0.28], max: [0.238, 0.1, 0.31]},
     appearance: {color: [0.35, 0.3, 0.25]}}
  - {name: handle-2, box: {min: [0.22, -0.1, 0.58], max: [0.238, 0.1, 0.61]},
     appearance: {color: [0.35, 0.3, 0.25]}}
  - {name: handle-3, box: {min: [0.22, -0.1, 0.88], max: [0.238, 0.1, 0.91]},
     appearance: {color: [0.35, 0.3, 0.25]}}
# ---------------------------------------------------------------- distractors (no class)
- name: chair
  class: null
  movable: true
  pose: {position: [3.1, 0.45, 0.0], yaw: 1.570796}
  box: {min: [-0.23, -0.23, 0.0], max: [0.23, 0.23, 0.9]}
  parts:
  - {name: seat, box: {min: [-0.23, -0.23, 0.42], max: [0.23, 0.23, 0.46]},
     appearance: {color: [0.6, 0.44, 0.27], texture: {kind: wood, scale: 0.04, amplitude: 0.25}}}
  - {name: back, box: {min: [-0.23, -0.23, 0.46], max: [-0.2, 0.23, 0.9]},
     appearance: {color: [0.6, 0.44, 0.27], texture: {kind: wood, scale: 0.04, amplitude: 0.25}}}
  - {name: leg-1, box: {min: [-0.22, -0.22, 0.0], max: [-0.18, -0.18, 0.42]}, appearance: {color: [0.5, 0.37, 0.23]}}
  - {name: leg-2, box: {min: [0.18, -0.22, 0.0], max: [0.22, -0.18, 0.42]}, appearance: {color: [0.5, 0.37, 0.23]}}
  - {name: leg-3, box: {min: [-0.22, 0.18, 0.0], max: [-0.18, 0.22, 0.42]}, appearance: {color: [0.5, 0.37, 0.23]}}
  - {name: leg-4, box: {min: [0.18, 0.18, 0.0], max: [0.22, 0.22, 0.42]}, appearance: {color: [0.5, 0.37, 0.23]}}
- name: bookshelf
  class: null
  movable: true
  pose: {position: [2.0, 3.12, 0.0], yaw: -1.570796}
  box: {min: [-0.17, -0.5, 0.0], max: [0.17, 0.5, 1.6]}
  parts:
  - {name: back, box: {min: [-0.17, -0.5, 0.0], max: [-0.15, 0.5, 1.6]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: side-1, box: {min: [-0.15, -0.5, 0.0], max: [0.17, -0.48, 1.6]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: side-2, box: {min: [-0.15, 0.48, 0.0], max: [0.17, 0.5, 1.6]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: board-1, box: {min: [-0.15, -0.48, 0.0], max: [0.17, 0.48, 0.05]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: board-2, box: {min: [-0.15, -0.48, 0.55], max: [0.17, 0.48, 0.57]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: board-3, box: {min: [-0.15, -0.48, 1.08], max: [0.17, 0.48, 1.1]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
  - {name: board-4, box: {min: [-0.15, -0.48, 1.58], max: [0.17, 0.48, 1.6]},
     appearance: {color: [0.64, 0.48, 0.3], texture: {kind: wood, scale: 0.05, amplitude: 0.2}}}
- name: white-cabinet
  class: null
  movable: true
  pose: {position: [4.4, -1.27, 0.0], yaw: 1.570796}
  box: {min: [-0.22, -0.4, 0.0], max: [0.22, 0.4, 0.9]}
  parts:
  - {name: body, box: {min: [-0.22, -0.4, 0.0], max: [0.2, 0.4, 0.9]},
     appearance: {color: [0.9, 0.9, 0.9], texture: {kind: noise, scale: 0.15, amplitude: 0.03}}}
  - {name: handle, box: {min: [0.2, -0.05, 0.6], max: [0.22, 0.05, 0.63]}, appearance: {color: [0.55, 0.55, 0.56]}}
- name: cardboard-box
  class: null
  movable: true
  pose: {position: [0.9, 2.9, 0.0], yaw: 0.3}
  box: {min: [-0.25, -0.2, 0.0], max: [0.25, 0.2, 0.35]}
  parts:
  - {name: box, box: {min: [-0.25, -0.2, 0.0], max: [0.25, 0.2, 0.35]},
     appearance: {color: [0.7, 0.56, 0.38], texture: {kind: noise, scale: 0.08, amplitude: 0.12}}}
- name: storage-box
  class: null
  movable: true
  pose: {position: [1.2, -1.2, 0.0], yaw: 0.0}
  box: {min: [-0.3, -0.2, 0.0], max: [0.3, 0.2, 0.5]}
  parts:
  - {name: box, box: {min: [-0.3, -0.2, 0.0], max: [0.3, 0.2, 0.5]},
     appearance: {color: [0.89, 0.88, 0.84], texture: {kind: stripes, scale: 0.1, amplitude: 0.05}}}
spots:
- {name: fridge-front-spot, object: room73b2-hitachi-fiesta-refrigerator, pose: {position: [0.92, 0.0, 0.0], yaw: 3.141593}}
- {name: table-front-spot, object: room73b2-karimoku-table, pose: {position: [-0.95, 0.0, 0.0], yaw: 0.0}}
- {name: drawer-front-spot, object: room73b2-hrp2-parts-drawer, pose: {position: [0.85, 0.0, 0.0], yaw: 3.141593}}
- {name: door-front-spot, object: room73b2-door-left, pose: {position: [0.9, -0.405, 0.0], yaw: 3.141593}}
