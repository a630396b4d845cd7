# rmc_exports: what other tools and controllers read from rmc's structures (docs/exports.md): URDF, DH / modified-DH
# tables, RAPL-3 ruler programs for the A465, compensated joint targets. Pure text generation from core structures.
add_library(rmc_exports
  src/controller_joints.cc
  src/urdf.cc
  src/dh_table.cc
  src/rapl3_program.cc
  src/pose_csv.cc
  src/compensated_targets.cc)
target_include_directories(rmc_exports PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# core/src: the core's private helpers for atomic files and exact number text (text_files.h).
target_include_directories(rmc_exports PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(rmc_exports PUBLIC rmc::core PRIVATE rmc_build_flags)

# The programs sit with the other tools in the build folder's tools/ (tests and docs look for them there).
foreach(tool rmc-export rmc-plan)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} ${PROJECT_SOURCE_DIR}/tools/${source}.cc)
  target_include_directories(${tool} PRIVATE ${PROJECT_SOURCE_DIR}/tools ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/core/src)
  target_link_libraries(${tool} PRIVATE rmc_exports CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
endforeach()
