# duck_posts task scene: what the arm is told before it starts. The target
# is unknown but for its region and colour; the obstacles are the known
# fixtures. The world is duck_posts.world.yaml.
# duck_posts: a rubber duck on the floor inside a loose ring of seven
# cylindrical posts. Unlike teapot_u the clutter is curved and sparse (the
# arm may pass between posts) and the arm has 3 sections; the target is the
# whole file (no mesh_index), taken with its node transforms.
#
# Duck extents in W, measured with Assimp after loading (scale 0.12, the pose
# below): x [-0.083, 0.115] (tail to beak, 0.199 m), y [-0.065, 0.074],
# z [0, 0.185]. The body is widest at z ~ 0.046 (x [-0.083, 0.103],
# y [-0.065, 0.074]); the head sits on top, x [-0.016, 0.115], z > 0.11.
format: tendril-scene/1
name: duck_posts_task

arm:
  # p0 behind the tail on the duck's -y side, at the body's widest height.
  # Base z axis along world +x (past the duck's flank), base x axis toward
  # the duck (world +y), y up: rpy [pi/2, 0, pi/2] gives
  # R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]].
  base:
    position: [-0.14, -0.093, 0.046]
    rpy: [1.5708, 0.0, 1.5708]
  # curvature_max * radius = 0.352, 0.351, 0.350; s_max = 2.5 s_min.
  sections:
    - {radius: 0.016, length: [0.080, 0.200], curvature_max: 22.0}
    - {radius: 0.013, length: [0.070, 0.175], curvature_max: 27.0}
    - {radius: 0.010, length: [0.060, 0.150], curvature_max: 35.0}
  # C0: contracted and straight, x from -0.14 to 0.07 along the flank.
  # Measured gaps (backbone distance minus radius): to the duck 0.0154 m
  # (section 2; sections 1, 3: 0.027, 0.018), to the nearest posts 0.019 m
  # (post_1) and 0.025 m (post_2), to the floor 0.030 m.
  initial:
    - {length: 0.080, curvature: 0.0, phi: 0.0}
    - {length: 0.070, curvature: 0.0, phi: 0.0}
    - {length: 0.060, curvature: 0.0, phi: 0.0}

target:
  name: duck
  # Unknown: only a region that holds the whole target is given,
  # the duck (x [-0.083, 0.115], y [-0.065, 0.074], z [0, 0.185]) with about 1 cm to spare.
  unknown:
    region:
      center: [0.016, 0.0045, 0.0935]
      size: [0.22, 0.16, 0.191]
    color:  # Its rgb [0.95, 0.8, 0.1] seen by the tip camera, in OpenCV HSV.
      hue: [20, 35]
      saturation: [100, 255]
      value: [30, 255]

obstacles:
  - name: floor
    box: [0.50, 0.50, 0.02]
    pose: {position: [0.0, 0.0, -0.01], rpy: [0, 0, 0]}
  # Vertical posts (cylinder axis = local z), radius 0.012, 0.25 m tall,
  # standing on the floor around the duck 0.13 to 0.17 m from its centre.
  - name: post_1
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [-0.10, -0.14, 0.125], rpy: [0, 0, 0]}
  - name: post_2
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [0.06, -0.14, 0.125], rpy: [0, 0, 0]}
  - name: post_3
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [0.17, -0.03, 0.125], rpy: [0, 0, 0]}
  - name: post_4
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [0.15, 0.11, 0.125], rpy: [0, 0, 0]}
  - name: post_5
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [0.02, 0.16, 0.125], rpy: [0, 0, 0]}
  - name: post_6
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [-0.12, 0.11, 0.125], rpy: [0, 0, 0]}
  - name: post_7
    cylinder: {radius: 0.012, length: 0.25}
    pose: {position: [-0.18, -0.02, 0.125], rpy: [0, 0, 0]}

contact:
  distance: 0.004
  friction: 0.6
  penetration_tolerance: 0.001

planner:
  strategy: farthest
  step: {length: 0.005, curvature: 0.25, phi: 0.05}

# The tip camera (not in deploy/scenes/duck_posts.yaml): perception needs it.
camera:
  width: 160
  height: 120
  fov_y: 1.0
  range: [0.02, 1.5]
