# The vision library (issue 4): ruler, camera and displacement-sensor models, the synthetic ruler camera, the ViSP
# measurement of graduations and the camera calibration. Every source file of vision/src belongs to it (new files
# are picked up at the next configure).
file(GLOB RMC_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(rmc_vision ${RMC_VISION_SOURCES})
add_library(rmc::vision ALIAS rmc_vision)
target_include_directories(rmc_vision PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# yaml_fields.h and text_files.h: the strict YAML reading and atomic writing shared with the core's file formats.
target_include_directories(rmc_vision PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# OpenCV and ViSP come in through their imported targets, whose include folders are SYSTEM for us: their headers'
# warnings do not stop our -Werror build. The ViSP targets are not namespaced (docs/dependencies.md).
target_link_libraries(rmc_vision
  PUBLIC rmc::core opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d visp_core visp_me
  PRIVATE rmc_build_flags)
