cmake_minimum_required(VERSION 3.25)
project(rmc VERSION 0.1.0 LANGUAGES CXX)

# ViSP 3.5's headers do not compile as C++20 (docs/dependencies.md), so the whole project is C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RMC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RMC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RmcDependencies)
include(RmcWarnings)

enable_testing()

add_subdirectory(core)
# vision/ (issue 4), lcmtypes/ and daemon/ (issue 5) join the build as their code lands.
foreach(area vision lcmtypes daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
add_subdirectory(tools)
if(RMC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RMC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# cmake --install, find_package(rmc), cpack -G DEB (docs/install.md).
include(RmcInstall)
