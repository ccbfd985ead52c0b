# tendril_mcap: our own MCAP reader, writer and recovery (no DDS inside);
# chunk compression from Debian's libzstd and liblz4, CRC-32 from its zlib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TENDRIL_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TENDRIL_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(TENDRIL_ZLIB REQUIRED IMPORTED_TARGET zlib)

add_library(tendril_mcap src/crc32.cc src/compression.cc src/record_parser.cc
            src/mapped_file.cc src/mcap_writer.cc src/mcap_reader.cc
            src/mcap_recover.cc src/mcap_info.cc)
target_include_directories(tendril_mcap PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_mcap PRIVATE PkgConfig::TENDRIL_ZSTD
                      PkgConfig::TENDRIL_LZ4 PkgConfig::TENDRIL_ZLIB
                      tendril_options)

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_mcap ${CMAKE_CURRENT_SOURCE_DIR}/test)
  # Every message of a file as our reader reads it, a line each (for the
  # conformance, record and tendril-plan tests).
  add_executable(mcap_dump test/mcap_dump.cc)
  target_link_libraries(mcap_dump PRIVATE tendril_mcap tendril_options)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_mcap ${CMAKE_CURRENT_SOURCE_DIR}/bench)
endif()
