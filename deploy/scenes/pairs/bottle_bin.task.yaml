# bottle_bin task scene: what the arm is told before it starts. The target
# is unknown but for its region and colour; the obstacles are the known
# fixtures. The world is bottle_bin.world.yaml.
# bottle_bin: a bottle standing in an open bin next to a rock. Unlike
# teapot_u the arm comes from above, hanging straight down into the bin
# beside the bottle, so its sections wrap in vertical planes first; the target
# is a closed mesh shipped with the scenes and one obstacle is a scanned mesh.
#
# Bottle (meshes/bottle.obj, metres, base centre at its origin): body radius
# 0.035 for z in [0, 0.14], shoulder, neck radius 0.013 up to z = 0.22.
# Rock (STL/Wuson.stl, scale 0.05, the pose below), measured with Assimp:
# x [-0.108, -0.062], y [-0.081, 0.081], z [0, 0.076].
format: tendril-scene/1
name: bottle_bin_task

arm:
  # p0 above the bin on the bottle's +x side; base z axis straight down,
  # base x axis toward the bottle (world -x), y = world +y:
  # rpy [0, pi, 0] gives R = Ry(pi) = [[-1, 0, 0], [0, 1, 0], [0, 0, -1]].
  base:
    position: [0.06, 0.0, 0.27]
    rpy: [0.0, 3.14159, 0.0]
  # curvature_max * radius = 0.345, 0.348, 0.351; s_max = 2.5 s_min.
  sections:
    - {radius: 0.015, length: [0.080, 0.200], curvature_max: 23.0}
    - {radius: 0.012, length: [0.070, 0.175], curvature_max: 29.0}
    - {radius: 0.009, length: [0.060, 0.150], curvature_max: 39.0}
  # C0: contracted and straight, from z = 0.27 down to z = 0.06. Measured
  # gaps (backbone distance minus radius): to the bottle 0.013 m (section 2
  # beside the body; sections 1, 3: 0.028, 0.016), to the +x bin wall
  # 0.078 m, to the floor 0.051 m (the tip), to the rock 0.115 m.
  initial:
    - {length: 0.080, curvature: 0.0, phi: 0.0}
    - {length: 0.070, curvature: 0.0, phi: 0.0}
    - {length: 0.060, curvature: 0.0, phi: 0.0}

target:
  name: bottle
  # Unknown: only a region that holds the whole target is given,
  # the bottle (radius 0.035, z [0, 0.22]) with 1 cm to spare; the rock (x <= -0.062) stays outside.
  unknown:
    region:
      center: [0, 0, 0.11]
      size: [0.09, 0.09, 0.228]
    color:  # Its rgb [0.1, 0.45, 0.85] seen by the tip camera, in OpenCV HSV.
      hue: [95, 115]
      saturation: [100, 255]
      value: [30, 255]

# The bin: inside x in [-0.15, 0.15], y in [-0.12, 0.12], z in [0, 0.14].
obstacles:
  - name: bin_floor
    box: [0.34, 0.28, 0.02]
    pose: {position: [0.0, 0.0, -0.01], rpy: [0, 0, 0]}
  - name: bin_wall_px
    box: [0.02, 0.28, 0.14]
    pose: {position: [0.16, 0.0, 0.07], rpy: [0, 0, 0]}
  - name: bin_wall_nx
    box: [0.02, 0.28, 0.14]
    pose: {position: [-0.16, 0.0, 0.07], rpy: [0, 0, 0]}
  - name: bin_wall_py
    box: [0.30, 0.02, 0.14]
    pose: {position: [0.0, 0.13, 0.07], rpy: [0, 0, 0]}
  - name: bin_wall_ny
    box: [0.30, 0.02, 0.14]
    pose: {position: [0.0, -0.13, 0.07], rpy: [0, 0, 0]}
  - name: rock
    # Wuson (y up, 1.5 units tall) scaled to 0.076 m and laid on the floor
    # on the bottle's -x side, 0.027 m from it.
    mesh: STL/Wuson.stl
    scale: 0.05
    pose: {position: [-0.085, 0.0, 0.0], rpy: [1.5708, 0, 0]}

contact:
  distance: 0.003
  friction: 0.4
  penetration_tolerance: 0.001

planner:
  strategy: random
  seed: 7
  repair_tries: 12

camera:
  width: 64
  height: 48
  fov_y: 1.2
  range: [0.01, 0.8]
