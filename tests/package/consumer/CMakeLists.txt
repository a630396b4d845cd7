# A project outside rmc that uses the installed rmc through find_package (scripts/check-package builds it).
cmake_minimum_required(VERSION 3.25)
project(rmc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(rmc 0.1 REQUIRED)
add_executable(rmc_consumer main.cc)
target_link_libraries(rmc_consumer PRIVATE rmc::core)
