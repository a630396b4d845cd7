# Every program prints the project's version with --version (tools/cli_common.h).
add_compile_definitions(RMC_VERSION="${PROJECT_VERSION}")

# Libraries the tools share with the daemon: the calibration report (HTML + SVG) and the exports (URDF, DH tables,
# RAPL-3 programs). Added first, so that the tools below can link them.
foreach(library report exports)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${library}/CMakeLists.txt)
    add_subdirectory(${library})
  endif()
endforeach()

add_executable(rmc-kin rmc_kin.cc)
target_link_libraries(rmc-kin PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)

# rmc-sim: a campaign plan (docs/plan-format.md) -> campaign and truth files (docs/formats.md).
add_executable(rmc-sim rmc_sim.cc)
target_link_libraries(rmc-sim PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)

# rmc-solve: a campaign file -> identified deviations, observability, validation, a calibrated robot file.
add_executable(rmc-solve rmc_solve.cc)
# --report DIR: the calibration report (tools/report, docs/report.md).
# --lcm-log: the campaign of an rmcd log, as the daemon solved it (daemon/rmcd, docs/rmcd.md).
target_link_libraries(rmc-solve PRIVATE rmc::core rmc::report rmc_rmcd CLI11::CLI11 nlohmann_json::nlohmann_json
  rmc_build_flags)
# rmc-design: candidate placements -> the ones that maximise an observability index, as a campaign plan.
add_executable(rmc-design rmc_design.cc)
target_link_libraries(rmc-design PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)

# --method svd exists when the truncated-SVD solver is part of the core library (core globs src/*.cc, so a new
# svd_calibration.cc re-runs the configuration and this test with it).
if(EXISTS ${PROJECT_SOURCE_DIR}/core/src/svd_calibration.cc)
  target_compile_definitions(rmc-solve PRIVATE RMC_HAVE_SVD_CALIBRATION=1)
endif()

# ---- vision tools (issue 4): rmc-render, rmc-measure, rmc-camcal ------------------------------------------------
if(TARGET rmc_vision)
  # rmc-render: the synthetic ruler camera's image at a pose, and its truth (docs/vision.md).
  add_executable(rmc-render rmc_render.cc)
  target_link_libraries(rmc-render PRIVATE rmc::vision CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)
  # rmc-measure: camera images of the ruler -> graduation, offsets, rotation, quality; annotated images.
  add_executable(rmc-measure rmc_measure.cc)
  target_link_libraries(rmc-measure PRIVATE rmc::vision CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)
  # rmc-camcal: camera calibration from checkerboard images; `rmc-camcal render` writes synthetic ones.
  add_executable(rmc-camcal rmc_camcal.cc)
  target_link_libraries(rmc-camcal PRIVATE rmc::vision CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)
endif()
