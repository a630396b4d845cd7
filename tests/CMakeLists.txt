# Every tests/test_*.cc is one GoogleTest program; ctest runs each test case on its own (gtest_discover_tests).
include(GoogleTest)
file(GLOB RMC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(source ${RMC_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # Each test links the libraries that exist (vision and lab join as they land).
  target_link_libraries(${name} PRIVATE rmc::core
    $<TARGET_NAME_IF_EXISTS:rmc_vision> $<TARGET_NAME_IF_EXISTS:rmc_lab>
    GTest::gtest GTest::gtest_main GTest::gmock rmc_build_flags)
  # The libraries of the programs (the daemon, the lab simulator, the report, the exports) link only into the tests
  # named after them (test_rmcd_*.cc, test_labsim_*.cc, ...), so each program's tests build on their own.
  foreach(prefix rmcd labsim report exports)
    if(name MATCHES "^test_${prefix}" AND TARGET rmc_${prefix})
      target_link_libraries(${name} PRIVATE rmc_${prefix})
    endif()
  endforeach()
  # Tests find robot files and reference tables through these, wherever the build folder is.
  target_compile_definitions(${name} PRIVATE
    RMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RMC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # A test that GTEST_SKIP()s (the lab bridge on a host without a multicast route) shows as skipped, not passed.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endforeach()
