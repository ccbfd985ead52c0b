# The planner stack, as three libraries that depend downward only:
#   tendril_model     the arm, its kinematics and IK, meshes, scenes, and
#                     scene/mesh/world I/O (no FCL);
#   tendril_geometry  distances, cross-sections, normals and the feasibility
#                     engine (FCL);
#   tendril_planner   Algorithms 1-3, strategies, repair, force closure and
#                     the result JSON;
#   tendril_viz       the plan image (OpenCV) the tools and services draw.
# Pure C++ with no middleware.
add_subdirectory(model)
add_subdirectory(geometry)
add_subdirectory(grasp)
add_subdirectory(viz)
