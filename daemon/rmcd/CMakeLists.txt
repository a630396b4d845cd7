# rmcd, the calibration daemon (docs/rmcd.md): the library rmc_rmcd of its logic (configuration, campaign state
# machine, log and replay, frame measurement, solve), and the programs rmcd and rmc-status.
file(GLOB RMC_RMCD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER RMC_RMCD_SOURCES EXCLUDE REGEX "_main\\.cc$")
add_library(rmc_rmcd ${RMC_RMCD_SOURCES})
target_include_directories(rmc_rmcd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# yaml_fields.h and text_files.h: the core's strict YAML and atomic file helpers.
target_include_directories(rmc_rmcd PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(rmc_rmcd
  PUBLIC rmc::lab rmc::core rmc_vision nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp rmc_report rmc_build_flags)

add_executable(rmcd src/rmcd_main.cc)
target_link_libraries(rmcd PRIVATE rmc_rmcd PkgConfig::SYSTEMD CLI11::CLI11 rmc_build_flags)
target_include_directories(rmcd PRIVATE ${PROJECT_SOURCE_DIR}/tools)

add_executable(rmc-status src/rmc_status_main.cc)
target_link_libraries(rmc-status PRIVATE rmc_rmcd CLI11::CLI11 rmc_build_flags)
target_include_directories(rmc-status PRIVATE ${PROJECT_SOURCE_DIR}/tools)

# tests/test_rmcd_process runs the programs: build them first (tests/ is read after this folder).
function(rmc_rmcd_test_dependencies)
  if(TARGET test_rmcd_process)
    add_dependencies(test_rmcd_process rmcd rmc-status)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rmc_rmcd_test_dependencies)

# bench/bench_rmcd_*.cc measure rmc_rmcd: link it (bench/ is read after this folder).
function(rmc_rmcd_bench_libraries)
  file(GLOB benches ${PROJECT_SOURCE_DIR}/bench/bench_rmcd_*.cc)
  foreach(source ${benches})
    get_filename_component(name ${source} NAME_WE)
    if(TARGET ${name})
      target_link_libraries(${name} PRIVATE rmc_rmcd)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rmc_rmcd_bench_libraries)
