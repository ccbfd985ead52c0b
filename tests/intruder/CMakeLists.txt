# tendril-intruder: the test tool that tries to read knots and to command
# the arm without the right credentials (distributed_security runs it).
add_executable(tendril-intruder tendril_intruder.cc)
target_link_libraries(tendril-intruder PRIVATE tendril_service_common
                      tendril_service_util tendril_options)
