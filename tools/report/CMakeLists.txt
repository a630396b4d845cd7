# rmc_report: the calibration report (docs/report.md): one self-contained HTML page with inline SVG plots drawn by
# our own small plotting module (src/plot/), and the same data as JSON. Used by rmc-solve --report and the daemon.
file(GLOB RMC_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/plot/*.cc)
add_library(rmc_report ${RMC_REPORT_SOURCES})
add_library(rmc::report ALIAS rmc_report)
# Installed and exported as rmc::report (cmake/RmcInstall.cmake): the headers' place differs in the build and installed.
target_include_directories(rmc_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The core's private helpers: atomic file writing (text_files.h).
target_include_directories(rmc_report PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(rmc_report PUBLIC rmc::core nlohmann_json::nlohmann_json PRIVATE rmc_build_flags)
