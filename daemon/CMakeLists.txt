# Every program prints the project's version with --version (tools/cli_common.h).
add_compile_definitions(RMC_VERSION="${PROJECT_VERSION}")

# The lab library (rmc_lab, rmc::lab): the A465 controller protocol over a serial line, the controller session,
# the C500C emulator on a pseudo-terminal, and LCM message helpers. Programs of the lab system (a465-bridge, later
# rmcd and rmc-labsim) are built here too.
file(GLOB RMC_LAB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER RMC_LAB_SOURCES EXCLUDE REGEX "_main\\.cc$")
add_library(rmc_lab ${RMC_LAB_SOURCES})
add_library(rmc::lab ALIAS rmc_lab)
target_include_directories(rmc_lab PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(Threads REQUIRED)
# OpenSSL's libcrypto: HMAC-SHA256 of the move commands (move_auth.cc).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(rmc_lab
  PUBLIC rmc::core rmc::lcmtypes Threads::Threads
  PRIVATE rmc_build_flags OpenSSL::Crypto)
# The core's strict YAML and text-file helpers, for the bridge's configuration file.
target_include_directories(rmc_lab PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

# a465-bridge: LCM <-> the C500C over a serial line. tools/cli_common.h: the exit codes and error reporting every
# rmc tool shares.
add_executable(a465-bridge src/a465_bridge_main.cc)
target_link_libraries(a465-bridge PRIVATE rmc::lab PkgConfig::SYSTEMD CLI11::CLI11 rmc_build_flags)
target_include_directories(a465-bridge PRIVATE ${PROJECT_SOURCE_DIR}/tools)

# tests/test_lab_bridge runs the a465-bridge program: build it first. tests/ is added after this folder, so the
# dependency is made once the whole project has been read.
function(rmc_lab_test_dependencies)
  if(TARGET test_lab_bridge)
    add_dependencies(test_lab_bridge a465-bridge)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rmc_lab_test_dependencies)

# rmcd (the calibration daemon) and rmc-labsim (the lab simulator) have folders of their own.
foreach(program rmcd labsim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${program}/CMakeLists.txt)
    add_subdirectory(${program})
  endif()
endforeach()
