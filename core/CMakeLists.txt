# One library: every source file of core/src belongs to it (new files are picked up at the next configure).
file(GLOB RMC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(rmc_core ${RMC_CORE_SOURCES})
add_library(rmc::core ALIAS rmc_core)
target_include_directories(rmc_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(rmc_core
  PUBLIC Eigen3::Eigen Ceres::ceres yaml-cpp
  PRIVATE rmc_build_flags PkgConfig::SLEEF)
target_compile_definitions(rmc_core PRIVATE RMC_HAVE_SLEEF=1)
# Ceres brings -fopenmp, with which Eigen splits every large matrix product over threads: on a loaded machine the
# threads' spinning costs more than the products (perf showed a fifth of a 3 x 80 solve in it), and rmc's speed
# targets are for one core. Public, so that every translation unit sees the same Eigen.
target_compile_definitions(rmc_core PUBLIC EIGEN_DONT_PARALLELIZE)
# The sanitizers must reach every program that links the library.
target_link_libraries(rmc_core INTERFACE rmc_sanitizers)
