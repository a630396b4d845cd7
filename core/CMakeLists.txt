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

# The closed-form stage of inverse kinematics in SIMD lanes, compiled a second time for AVX2 (four doubles in one
# register instead of two pairs): inverse_kinematics.cc takes this build at run time where the processor has AVX2.
# The same source in its own inline namespace (core/src/simd_target.h), without FMA, so both builds give the same
# results to the last bit; tests/test_inverse_kinematics.cc compares them and checks that this build's objects
# define nothing outside that namespace that the linker could take for the baseline's.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_library(rmc_core_avx2 OBJECT src/ik_candidates.cc src/pieper.cc src/lane_kinematics.cc)
  target_compile_options(rmc_core_avx2 PRIVATE -mavx2)
  target_include_directories(rmc_core_avx2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(rmc_core_avx2 PRIVATE rmc_build_flags PkgConfig::SLEEF Eigen3::Eigen)
  target_compile_definitions(rmc_core_avx2 PRIVATE RMC_HAVE_SLEEF=1 EIGEN_DONT_PARALLELIZE)
  target_sources(rmc_core PRIVATE $<TARGET_OBJECTS:rmc_core_avx2>)
  set_source_files_properties(src/inverse_kinematics.cc PROPERTIES COMPILE_DEFINITIONS RMC_HAVE_AVX2_BUILD=1)
endif()
if(TARGET rmc_core_avx2 AND RMC_BUILD_TESTS)
  add_test(NAME core_avx2_build_defines_only_its_own_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:rmc_core_avx2>" -DNAMESPACE=avx2
            -DENTRY_SUFFIX=Avx2 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_simd_symbols.cmake)
  set_tests_properties(core_avx2_build_defines_only_its_own_symbols PROPERTIES LABELS short)
endif()
