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
# register instead of two pairs): inverse_kinematics.cc takes this build at run time where the processor has AVX2 and
# FMA (which SLEEF's AVX2 sincos uses). The same sources in their own inline namespace (core/src/simd_target.h,
# chosen by RMC_SIMD_BUILD_AVX2, not by the compiler's flags), with fused multiply-adds off in both builds, so both
# give the same results to the last bit (tests/test_ik_simd_builds.cc).
#
# Only in optimised builds without sanitizers: an object compiled with -mavx2 must not define anything outside its
# namespace that the linker could take for the baseline's (an out-of-line Eigen or std:: template would then run
# AVX2 instructions everywhere and stop a processor without AVX2). Optimised, everything such is inlined; Debug,
# MinSizeRel and sanitizer builds leave copies out of line, so they get the baseline build only. The check after
# linking rmc_core (core/check_simd_symbols.cmake) fails the build if that ever changes.
set(RMC_IK_LANE_SOURCES src/ik_candidates.cc src/pieper.cc src/lane_kinematics.cc)
set_source_files_properties(${RMC_IK_LANE_SOURCES} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$"
   AND NOT RMC_SANITIZE)
  add_library(rmc_core_avx2 OBJECT ${RMC_IK_LANE_SOURCES})
  target_compile_options(rmc_core_avx2 PRIVATE -mavx2)
  target_include_directories(rmc_core_avx2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(rmc_core_avx2 PRIVATE rmc_build_flags PkgConfig::SLEEF Eigen3::Eigen)
  target_compile_definitions(rmc_core_avx2 PRIVATE RMC_SIMD_BUILD_AVX2=1 RMC_HAVE_SLEEF=1 EIGEN_DONT_PARALLELIZE)
  set_target_properties(rmc_core_avx2 PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(rmc_core PRIVATE $<TARGET_OBJECTS:rmc_core_avx2>)
  # Build tree only (tests, benchmarks): whether this build exists. Installed consumers do not need to know.
  target_compile_definitions(rmc_core PUBLIC $<BUILD_INTERFACE:RMC_HAVE_AVX2_BUILD=1>)
  add_custom_command(TARGET rmc_core POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:rmc_core_avx2>" -DNAMESPACE=avx2
            -DENTRY_SUFFIX=Avx2 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_simd_symbols.cmake
    COMMENT "Checking that the AVX2 build of inverse kinematics defines only its own symbols" VERBATIM)
endif()
