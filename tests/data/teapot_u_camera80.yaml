# teapot_u (deploy/scenes/teapot_u.yaml) with an 80x60 tip camera: the scene of
# tests/data/teapot_u_grasp.mcap, whose depth frames are then a quarter the
# size (make_replay_recording.sh). Everything else as teapot_u.
# teapot_u: the paper's Table I scene. A Utah teapot stands on a table inside
# a tight U-shaped cubby (back wall, two side walls, a shelf above, open
# front); a 4-section arm starts as a contracted straight stick slid in from
# the open front through the narrow slot between the teapot and the right
# wall (the paper's Fig. 6), close to the wall to keep room from the teapot.
#
# Frames: W has z up; the table top is z = 0; the open front faces -y.
# Teapot extents in W, measured with Assimp after loading (mesh 1, scale 0.1,
# the pose below): x [-0.1106, 0.1106], y [-0.1659, 0.1895], z [0, 0.1742].
# The handle points to -y (tip y = -0.166, z 0.039..0.124), the spout to +y
# (tip y = 0.190, z 0.043..0.137); spout to handle 0.355 m. The body is round
# about the z axis; its radius by height z: 0.062 (z 0), 0.097 (0.02),
# 0.109 (0.04), 0.1106 (0.05, widest), 0.108 (0.07), 0.099 (0.10),
# 0.085 (0.13); the lid knob tops out at z = 0.174.
format: tendril-scene/1
name: teapot_u

arm:
  # p0 at the mouth of the U, at z = 0.035, on the line x = 0.1345 that runs
  # along the slot. That height keeps the arm's plane just below the roots of
  # the spout and handle (separate patches of the mesh that begin at
  # z = 0.035), so the cross-section the sections follow is the body's round
  # contour; the upper part of the tube still meets the body where it widens
  # (0.111 at z = 0.05). The base z axis (section 1's tangent) points along
  # world +y, into the cubby; the base x axis, toward which a section with
  # phi = 0 bends, points at the teapot (world -x); y points up.
  # rpy [pi/2, 0, pi] gives R = Rz(pi) Ry(0) Rx(pi/2) =
  # [[-1, 0, 0], [0, 0, 1], [0, 1, 0]] (columns: x = -x_W, y = z_W, z = y_W).
  base:
    position: [0.1345, -0.20, 0.035]
    rpy: [1.5708, 0.0, 3.14159]
  # Radii shrink toward the tip; s_max = 2.5 s_min; curvature_max * radius
  # = 0.350, 0.340, 0.350, 0.352 (< 1, the inner side never folds), so a
  # section curls down to a circle of radius about 3 w around the teapot.
  sections:
    - {radius: 0.020, length: [0.100, 0.250], curvature_max: 17.5}
    - {radius: 0.017, length: [0.090, 0.225], curvature_max: 20.0}
    - {radius: 0.014, length: [0.080, 0.200], curvature_max: 25.0}
    - {radius: 0.011, length: [0.070, 0.175], curvature_max: 32.0}
  # C0: contracted (s = s_min) and straight, from y = -0.20 to y = 0.14, so
  # the tip reaches past the body's far side (y = 0.11). Measured gaps (the
  # backbone's distance minus the section's radius, brute force): to the
  # teapot 0.0113 m (section 2 beside the widest part; sections 1, 3, 4:
  # 0.040, 0.013, 0.033), to the right wall 0.0065 m (section 1), both
  # within 0.6 x 0.020 = 0.012 m; to the table 0.015 m, to the shelf 0.145 m.
  initial:
    - {length: 0.100, curvature: 0.0, phi: 0.0}
    - {length: 0.090, curvature: 0.0, phi: 0.0}
    - {length: 0.080, curvature: 0.0, phi: 0.0}
    - {length: 0.070, curvature: 0.0, phi: 0.0}

target:
  name: teapot
  # The file holds one mesh, instanced twice by its nodes: mesh_index 1
  # (1-based) takes it once, in the file's own coordinates (inches scaled to
  # metres by the file's unit, 0.0254, and y up). scale 0.1 makes it 0.355 m
  # long; rpy [pi/2, 0, pi/2] stands it upright (its y to world z) with spout
  # and handle along world y. Its base sits on the table top at z = 0.
  mesh: Collada/teapot_instancenodes.DAE
  mesh_index: 1
  scale: 0.1
  pose: {position: [0.0, 0.0, 0.0], rpy: [1.5708, 0.0, 1.5708]}

# The cubby: inside x in [-0.19, 0.161], y in [-0.22, 0.26], z in [0, 0.20].
# Boxes are full extents centred on the pose.
obstacles:
  - name: table
    # Top face at z = 0, under everything.
    box: [0.70, 0.70, 0.04]
    pose: {position: [0.0, 0.03, -0.02], rpy: [0, 0, 0]}
  - name: back_wall
    # Inner face y = 0.26: 0.070 m behind the spout tip, 0.15 m behind the
    # body, room for the arm to wrap around the back.
    box: [0.391, 0.02, 0.20]
    pose: {position: [-0.0145, 0.27, 0.10], rpy: [0, 0, 0]}
  - name: wall_right
    # Inner face x = 0.161: the narrow slot's far side, 0.0504 m from the
    # teapot's widest point; the arm (diameter 0.04 at the base) fills it
    # but for the gaps above.
    box: [0.02, 0.48, 0.20]
    pose: {position: [0.171, 0.02, 0.10], rpy: [0, 0, 0]}
  - name: wall_left
    # Inner face x = -0.19: 0.079 m beside the body, room to wrap around.
    box: [0.02, 0.48, 0.20]
    pose: {position: [-0.20, 0.02, 0.10], rpy: [0, 0, 0]}
  - name: shelf
    # Underside z = 0.20: 0.026 m above the lid knob; no way over the top.
    box: [0.391, 0.50, 0.02]
    pose: {position: [-0.0145, 0.03, 0.21], rpy: [0, 0, 0]}

contact:
  distance: 0.004
  friction: 0.5
  penetration_tolerance: 0.001

planner:
  strategy: nearest
  seed: 1
  step: {length: 0.005, curvature: 0.25, phi: 0.05}
  repair_tries: 8

camera:
  width: 80
  height: 60
  fov_y: 1.0
  range: [0.02, 1.5]
