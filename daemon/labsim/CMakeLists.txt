# The lab simulator (issue 5): rmc_labsim (the simulated robot, camera, displacement sensor and operator on LCM,
# with the C500C emulator of rmc_lab on a pseudo-terminal) and the program rmc-labsim. docs/labsim.md.
file(GLOB RMC_LABSIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER RMC_LABSIM_SOURCES EXCLUDE REGEX "_main\\.cc$")
add_library(rmc_labsim ${RMC_LABSIM_SOURCES})
target_include_directories(rmc_labsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rmc_labsim
  PUBLIC rmc::lab rmc::vision
  PRIVATE rmc_build_flags)
# The core's strict YAML and text-file helpers, for the simulator's configuration file.
target_include_directories(rmc_labsim PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

add_executable(rmc-labsim src/labsim_main.cc)
target_link_libraries(rmc-labsim PRIVATE rmc_labsim CLI11::CLI11 rmc_build_flags)
target_include_directories(rmc-labsim PRIVATE ${PROJECT_SOURCE_DIR}/tools)

# bench/CMakeLists.txt links the libraries of core, vision and lab only; the simulator's benchmark needs its own.
function(rmc_labsim_bench_library)
  if(TARGET bench_labsim_capture)
    target_link_libraries(bench_labsim_capture PRIVATE rmc_labsim)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rmc_labsim_bench_library)

# tests/test_labsim_process runs rmc-labsim and a465-bridge as programs: build them first (tests/ is read after
# this folder, so the dependency is made once the whole project has been read).
function(rmc_labsim_test_dependencies)
  if(TARGET test_labsim_process)
    add_dependencies(test_labsim_process rmc-labsim a465-bridge)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rmc_labsim_test_dependencies)
