# tendril_msgs: every DDS topic type, generated from the IDL files here by
# fastddsgen at build time (with type objects and ROS 2 type names). Only
# services/ links it; the core libraries never see DDS.

set(TENDRIL_IDL_FILES
  builtin_interfaces/msg/Time.idl
  std_msgs/msg/Header.idl
  sensor_msgs/msg/RegionOfInterest.idl
  sensor_msgs/msg/Image.idl
  sensor_msgs/msg/CameraInfo.idl
  tendril/msg/Arm.idl
  tendril/msg/Plan.idl
  tendril/msg/PartialMesh.idl
  tendril/msg/MeshBlocks.idl
  octomap_msgs/msg/Octomap.idl
  tendril/msg/Executor.idl
  tendril/msg/Sim.idl)

set(TENDRIL_MSGS_ROOT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_all_idl)
foreach(_idl ${TENDRIL_IDL_FILES})
  list(APPEND _all_idl ${CMAKE_CURRENT_SOURCE_DIR}/${_idl})
endforeach()

set(_generated)
foreach(_idl ${TENDRIL_IDL_FILES})
  get_filename_component(_dir ${_idl} DIRECTORY)
  get_filename_component(_name ${_idl} NAME_WE)
  set(_out ${TENDRIL_MSGS_ROOT}/${_dir})
  set(_files
    ${_out}/${_name}.cxx ${_out}/${_name}.h
    ${_out}/${_name}PubSubTypes.cxx ${_out}/${_name}PubSubTypes.h
    ${_out}/${_name}TypeObject.cxx ${_out}/${_name}TypeObject.h)
  # fastddsgen also writes the types of included files into ${_out}; only
  # the files named after this IDL are compiled from here.
  add_custom_command(
    OUTPUT ${_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
    COMMAND ${FASTDDSGEN} -typeobject -typeros2 -replace -cs
            -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${_out}
            ${CMAKE_CURRENT_SOURCE_DIR}/${_idl} > ${_out}/${_name}.log
    DEPENDS ${_all_idl}
    COMMENT "fastddsgen ${_idl}"
    VERBATIM)
  list(APPEND _generated ${_out}/${_name}.cxx ${_out}/${_name}PubSubTypes.cxx
       ${_out}/${_name}TypeObject.cxx)
endforeach()

add_library(tendril_msgs ${_generated})
target_include_directories(tendril_msgs SYSTEM PUBLIC ${TENDRIL_MSGS_ROOT})
target_link_libraries(tendril_msgs PUBLIC fastrtps fastcdr)
# Generated code: not held to the project's warning flags.
target_compile_options(tendril_msgs PRIVATE -w)
