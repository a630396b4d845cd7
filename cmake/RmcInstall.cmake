# Installation (`cmake --install`), the CMake package other projects find with find_package(rmc), and the Debian
# package CPack builds (`cpack -G DEB` in the build folder). docs/install.md says what goes where and why.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- libraries and headers: rmc::core, rmc::vision, rmc::lab, rmc::lcmtypes, rmc::exports, rmc::report --------------------------------------
set(rmc_exported_libraries "")
foreach(library core vision lab lcmtypes exports report)
  if(TARGET rmc_${library})
    set_target_properties(rmc_${library} PROPERTIES EXPORT_NAME ${library})
    list(APPEND rmc_exported_libraries rmc_${library})
  endif()
endforeach()
# The static libraries name their private build flags (warnings, sanitizers) as link-only dependencies: they travel
# with them, and carry nothing but the sanitizers' link options when RMC_SANITIZE is on.
foreach(flags rmc_build_flags rmc_warnings rmc_sanitizers)
  set_target_properties(${flags} PROPERTIES EXPORT_NAME detail_${flags})
endforeach()
install(TARGETS ${rmc_exported_libraries} rmc_build_flags rmc_warnings rmc_sanitizers
  EXPORT rmcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/rmc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(area vision daemon tools/exports tools/report)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${area}/include/rmc)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${area}/include/rmc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endforeach()
if(TARGET rmc_lcmtypes)
  # lcm-gen's C++ headers of the messages (rmc_lcm/*.hpp).
  install(DIRECTORY ${PROJECT_BINARY_DIR}/lcmtypes/cpp/rmc_lcm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

set(rmc_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rmc)
# What rmcConfig.cmake must find for the libraries this build has.
set(RMC_EXPORTS_VISION FALSE)
set(RMC_EXPORTS_LAB FALSE)
if(TARGET rmc_vision)
  set(RMC_EXPORTS_VISION TRUE)
endif()
if(TARGET rmc_lab)
  set(RMC_EXPORTS_LAB TRUE)
endif()
install(EXPORT rmcTargets NAMESPACE rmc:: FILE rmcTargets.cmake DESTINATION ${rmc_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rmcConfig.cmake.in ${PROJECT_BINARY_DIR}/rmcConfig.cmake
  INSTALL_DESTINATION ${rmc_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rmcConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rmcConfig.cmake ${PROJECT_BINARY_DIR}/rmcConfigVersion.cmake
  DESTINATION ${rmc_cmake_dir})

# ---- programs ------------------------------------------------------------------------------------------------------
set(rmc_programs rmc-kin rmc-sim rmc-solve rmc-design rmc-render rmc-measure rmc-camcal rmc-export rmc-plan
                 a465-bridge rmcd rmc-status rmc-labsim)
foreach(program ${rmc_programs})
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

# ---- data: robots, cameras, rulers, sensors, campaigns, the daemon's and simulator's configurations --------------
foreach(kind robots cameras rulers sensors campaigns daemon labsim)
  if(EXISTS ${PROJECT_SOURCE_DIR}/config/${kind})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/${kind} DESTINATION ${CMAKE_INSTALL_DATADIR}/rmc)
  endif()
endforeach()
if(EXISTS ${PROJECT_SOURCE_DIR}/config/systemd/rmcd.service)
  # Debian's systemd reads units from /lib/systemd/system (not under the /usr prefix on bookworm).
  set(RMC_SYSTEMD_UNIT_DIR /lib/systemd/system CACHE PATH "Where the rmcd unit file is installed")
  install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/rmcd.service ${PROJECT_SOURCE_DIR}/config/systemd/a465-bridge.service
          DESTINATION ${RMC_SYSTEMD_UNIT_DIR})
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md"
        PATTERN "*.png" PATTERN "*.svg")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# ---- the Debian package --------------------------------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rmc)
set(CPACK_PACKAGE_VENDOR "rmc developers")
set(CPACK_PACKAGE_CONTACT "rmc developers <rmc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "robot calibration with the Relative Measurement Concept")
set(CPACK_PACKAGE_DESCRIPTION
    "Calibrates six-axis serial robots from camera measurements along a precision ruler (the Relative Measurement "
    "Concept): kinematics, identification with Ceres, observability, compensation, the lab daemon rmcd, the A465 "
    "controller bridge, a lab simulator, and the libraries with a CMake package.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The run-time libraries the programs link, found by dpkg-shlibdeps (package dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The CMake package needs the headers of what rmc's own headers include.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libceres-dev, libeigen3-dev, libyaml-cpp-dev, libopencv-dev, libvisp-dev, liblcm-dev, libsleef-dev")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/packaging/postinst)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
