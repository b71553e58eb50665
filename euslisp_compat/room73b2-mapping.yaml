# JSK room 73B2's EusLisp object names -> this package's classes (eus_scene_to_world --mapping).
# First matching rule wins; objects no rule matches become obstacles in no class.
classes: [background, refrigerator, table, drawer, door]
rules:
- {regex: '^room73b2-door-(left|right)$', class: door, movable: false}
- {contains: hitachi-fiesta-refrigerator, class: refrigerator}
- {contains: karimoku-table, class: table}
- {contains: hrp2-parts-drawer, class: drawer}
world:
  name: room73b2
  frame_id: map
