add_executable(rmc-kin rmc_kin.cc)
target_link_libraries(rmc-kin PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)

# rmc-sim: a campaign plan (docs/plan-format.md) -> campaign and truth files (docs/formats.md).
add_executable(rmc-sim rmc_sim.cc)
target_link_libraries(rmc-sim PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)

# rmc-solve: a campaign file -> identified deviations, observability, validation, a calibrated robot file.
add_executable(rmc-solve rmc_solve.cc)
target_link_libraries(rmc-solve PRIVATE rmc::core CLI11::CLI11 nlohmann_json::nlohmann_json rmc_build_flags)
# --method svd exists when the truncated-SVD solver is part of the core library (core globs src/*.cc, so a new
# svd_calibration.cc re-runs the configuration and this test with it).
if(EXISTS ${PROJECT_SOURCE_DIR}/core/src/svd_calibration.cc)
  target_compile_definitions(rmc-solve PRIVATE RMC_HAVE_SVD_CALIBRATION=1)
endif()
