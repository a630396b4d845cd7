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
  # Programs whose tests take minutes of numbers, not of memory handling (the lab end to end, the 50-seed
  # consistency of the covariance): label "long", which the sanitizer pass of scripts/test leaves to the Release pass.
  set(labels short)
  if(name MATCHES "^test_(rmcd_end_to_end|calibration_consistency)$")
    set(labels long)
  endif()
  # ctest -j starts the tests of highest COST first. A clean build folder has no measured costs yet, so the programs
  # with tests of many seconds (their longest test's seconds in the Release pass; the sanitizer pass keeps the order)
  # say so here: they start first and the short tests fill the other cores around them.
  set(cost 0)
  if(name MATCHES "^test_(rmcd_end_to_end|vision_measure)$")
    set(cost 40)
  elseif(name MATCHES "^test_(calibration_consistency|vision_rotation|vision_tilt|vision_camcal|vision_index)$")
    set(cost 15)
  elseif(name MATCHES "^test_(labsim_session|report_chromium|vision_render_tool|tools|rmcd_loop|rmcd_process)$")
    set(cost 3)
  endif()
  # A test that GTEST_SKIP()s (the lab bridge on a host without a multicast route) shows as skipped, not passed.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${labels} COST ${cost}
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endforeach()

# The end-to-end test runs the lab's programs through scripts/simulated-lab: build them first.
if(TARGET test_rmcd_end_to_end)
  add_dependencies(test_rmcd_end_to_end rmc-labsim a465-bridge rmcd rmc-status rmc-solve)
endif()

# The installation, find_package(rmc) and the Debian package (scripts/check-package, docs/install.md). Not in the
# sanitizer build: its programs need the sanitizer runtimes, which a package does not declare.
if(NOT RMC_SANITIZE)
  add_test(NAME package_install_and_deb COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-package ${PROJECT_BINARY_DIR})
  set_tests_properties(package_install_and_deb PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# The systemd units verify with systemd-analyze and carry the promised settings (scripts/check-units, docs/rmcd.md
# "Units"); skipped on a host without systemd-analyze.
if(TARGET rmcd AND TARGET a465-bridge)
  add_test(NAME systemd_units_verify COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-units ${PROJECT_BINARY_DIR})
  set_tests_properties(systemd_units_verify PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS short)
endif()
