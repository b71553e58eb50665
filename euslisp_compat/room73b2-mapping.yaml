# JSK room 73B2's EusLisp object names -> this package's classes (eus_scene_to_world --mapping).
# First matching rule wins; objects no rule matches become obstacles in no class. The rules cover
# EusLisp's models/room73b2-scene.l (the version with spots) and the package's own room73b2 world.
classes: [background, refrigerator, table, drawer, door]
rules:
- {regex: '^room73b2-door-(left|right)$', class: door, movable: false}
- {contains: hitachi-fiesta-refrigerator, class: refrigerator}
- {contains: karimoku-table, class: table}
- {contains: karimoku-1200-desk, class: table}
- {contains: hrp2-parts-drawer, class: drawer}
# Which object each of the scene's spots belongs to, so that it moves with it (the scene file does
# not say). Spots not listed stay on the floor (eus_scene_to_world warns of each).
spots:
  fridge-front-spot: room73b2-hitachi-fiesta-refrigerator
  table-spot: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-table-front: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-table-back: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-table-side: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-beside-chair: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-chair-back: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-far-chair-back: room73b2-karimoku-1200-desk
  /eng2/7f/room73B2-sink-front: room73b2-kitchen
  /eng2/7f/room73B2-front-of-kitchenboard: room73b2-kitchen
  cook-spot: room73b2-kitchen
  /eng2/7f/room73B2-front-of-tv: room73b2-sharp-52-aquostv
  coe-spot: room73b2-coe-450-shelf
world:
  symmetric_classes: [table]   # a table looks the same turned 180 deg
  name: room73b2
  frame_id: map
  robot_start: init-spot   # JSK's start, just inside the doors
