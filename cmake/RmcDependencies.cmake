# Every dependency of the design is a Debian 12 package; a missing one stops configure and names the package.
# scripts/setup installs them all.
find_package(PkgConfig QUIET)

macro(rmc_require found package what)
  if(NOT ${found})
    message(FATAL_ERROR "rmc needs ${what}: install the Debian package '${package}' "
                        "(apt-get install ${package}, or run scripts/setup)")
  endif()
endmacro()

rmc_require(PKG_CONFIG_FOUND pkg-config "pkg-config")

find_package(Eigen3 3.4 QUIET NO_MODULE)
rmc_require(Eigen3_FOUND libeigen3-dev "Eigen 3.4")

# Ceres brings SuiteSparse (CHOLMOD, SPQR) with it: its Debian build has them compiled in.
# SLEEF: vectorised sincos for the joint angles of forward kinematics (core/src/joint_trigonometry.cc).
pkg_check_modules(SLEEF QUIET IMPORTED_TARGET sleef)
rmc_require(SLEEF_FOUND libsleef-dev "SLEEF")

find_package(Ceres 2.1 QUIET)
rmc_require(Ceres_FOUND libceres-dev "Ceres Solver 2.1")
pkg_check_modules(SUITESPARSE QUIET cholmod spqr)
if(NOT SUITESPARSE_FOUND)
  find_path(SUITESPARSE_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse)
  rmc_require(SUITESPARSE_CHOLMOD_INCLUDE libsuitesparse-dev "SuiteSparse (CHOLMOD)")
endif()

find_package(yaml-cpp 0.7 QUIET)
rmc_require(yaml-cpp_FOUND libyaml-cpp-dev "yaml-cpp 0.7")

find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs calib3d)
rmc_require(OpenCV_FOUND libopencv-dev "OpenCV 4")

find_package(VISP 3.5 QUIET COMPONENTS core me blob)
rmc_require(VISP_FOUND libvisp-dev "ViSP 3.5")

pkg_check_modules(LCM QUIET IMPORTED_TARGET lcm)
rmc_require(LCM_FOUND liblcm-dev "LCM 1.3")
find_program(LCM_GEN lcm-gen)
rmc_require(LCM_GEN liblcm-bin "lcm-gen")

pkg_check_modules(SYSTEMD QUIET IMPORTED_TARGET libsystemd)
rmc_require(SYSTEMD_FOUND libsystemd-dev "libsystemd")

find_package(CLI11 2 QUIET CONFIG)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp)
  rmc_require(CLI11_INCLUDE_DIR libcli11-dev "CLI11")
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${CLI11_INCLUDE_DIR}")
endif()

find_package(nlohmann_json 3 QUIET)
rmc_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

if(RMC_BUILD_TESTS)
  find_package(GTest QUIET)
  rmc_require(GTest_FOUND "libgtest-dev libgmock-dev" "GoogleTest")
endif()
if(RMC_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  rmc_require(benchmark_FOUND libbenchmark-dev "Google Benchmark")
endif()
