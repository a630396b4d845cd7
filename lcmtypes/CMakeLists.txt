# The LCM messages of the lab system (docs/messages.md). lcm-gen turns the .lcm files into header-only C++ (and,
# with a JDK, a jar of Java classes for lcm-spy) in the build tree at build time; editing a .lcm file regenerates.

# One list of types, checked against the folder, so that a new .lcm file cannot be forgotten here (nor a type
# listed here without its file).
set(RMC_LCM_TYPES
  heartbeat_t
  joint_state_t
  move_command_t
  move_status_t
  bridge_session_t
  capture_request_t
  camera_frame_t
  displacement_reading_t
  ruler_measurement_t
  campaign_command_t
  campaign_status_t
  calibration_result_t)
set(RMC_LCM_PACKAGE rmc_lcm)

file(GLOB lcm_files_in_folder CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(lcm_files "")
set(listed_files "")
foreach(type ${RMC_LCM_TYPES})
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm)
  list(APPEND listed_files ${type}.lcm)
endforeach()
list(SORT lcm_files_in_folder)
list(SORT listed_files)
if(NOT lcm_files_in_folder STREQUAL listed_files)
  message(FATAL_ERROR "lcmtypes/: the .lcm files (${lcm_files_in_folder}) and RMC_LCM_TYPES in "
                      "lcmtypes/CMakeLists.txt (${listed_files}) disagree")
endif()

# ---- C++ ---------------------------------------------------------------------------------------------------------
set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(cpp_headers "")
foreach(type ${RMC_LCM_TYPES})
  list(APPEND cpp_headers ${cpp_dir}/${RMC_LCM_PACKAGE}/${type}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${cpp_headers}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${cpp_dir} --cpp-std c++11 ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: C++ headers of the rmc messages"
  VERBATIM)
add_custom_target(rmc_lcmtypes_cpp DEPENDS ${cpp_headers})

add_library(rmc_lcmtypes INTERFACE)
add_library(rmc::lcmtypes ALIAS rmc_lcmtypes)
add_dependencies(rmc_lcmtypes rmc_lcmtypes_cpp)
# SYSTEM: the generated code uses C-style casts, which our warning flags would turn into errors.
target_include_directories(rmc_lcmtypes SYSTEM INTERFACE $<BUILD_INTERFACE:${cpp_dir}> $<INSTALL_INTERFACE:include>)
target_link_libraries(rmc_lcmtypes INTERFACE PkgConfig::LCM)

# ---- Java: a jar for lcm-spy, and the rmc-spy launcher (only with a JDK) -------------------------------------------
find_package(Java 11 QUIET COMPONENTS Development Runtime)
pkg_get_variable(RMC_LCM_JAR lcm-java classpath)
if(NOT RMC_LCM_JAR)
  set(RMC_LCM_JAR /usr/share/java/lcm.jar)
endif()

set(java_check_classes ${RMC_LCM_TYPES})
list(TRANSFORM java_check_classes PREPEND ${RMC_LCM_PACKAGE}.)

if(Java_FOUND AND Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND EXISTS ${RMC_LCM_JAR})
  set(java_src ${CMAKE_CURRENT_BINARY_DIR}/java_src)
  set(java_classes ${CMAKE_CURRENT_BINARY_DIR}/java_classes)
  set(RMC_LCMTYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/rmc_lcmtypes.jar)
  set(java_sources "")
  foreach(type ${RMC_LCM_TYPES})
    list(APPEND java_sources ${java_src}/${RMC_LCM_PACKAGE}/${type}.java)
  endforeach()
  # Sources and classes are made afresh each time, so that a removed type leaves no stale class in the jar.
  add_custom_command(
    OUTPUT ${RMC_LCMTYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_src} ${java_classes}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_src} ${java_classes}
    COMMAND ${LCM_GEN} --java --jpath ${java_src} ${lcm_files}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${RMC_LCM_JAR} -d ${java_classes} ${java_sources}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${RMC_LCMTYPES_JAR} -C ${java_classes} .
    DEPENDS ${lcm_files}
    COMMENT "lcm-gen, javac, jar: rmc_lcmtypes.jar for lcm-spy"
    VERBATIM)

  # The check that every class loads and that lcm-spy's own type database finds it (tests below).
  set(java_check_dir ${CMAKE_CURRENT_BINARY_DIR}/java_check)
  add_custom_command(
    OUTPUT ${java_check_dir}/RmcTypesCheck.class
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_check_dir}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${RMC_LCM_JAR} -d ${java_check_dir}
            ${CMAKE_CURRENT_SOURCE_DIR}/RmcTypesCheck.java
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/RmcTypesCheck.java
    COMMENT "javac: RmcTypesCheck"
    VERBATIM)
  add_custom_target(rmc_lcmtypes_jar ALL DEPENDS ${RMC_LCMTYPES_JAR} ${java_check_dir}/RmcTypesCheck.class)

  # rmc-spy: one copy for the build tree (this jar), one for installation (the installed jar).
  include(GNUInstallDirs)
  set(RMC_SPY_LCM_JAR ${RMC_LCM_JAR})
  set(RMC_SPY_TYPES_JAR ${RMC_LCMTYPES_JAR})
  configure_file(rmc-spy.in ${PROJECT_BINARY_DIR}/rmc-spy @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  set(RMC_SPY_TYPES_JAR ${CMAKE_INSTALL_FULL_DATADIR}/java/rmc_lcmtypes.jar)
  configure_file(rmc-spy.in ${CMAKE_CURRENT_BINARY_DIR}/install/rmc-spy @ONLY)
  install(FILES ${RMC_LCMTYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
  install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/install/rmc-spy DESTINATION ${CMAKE_INSTALL_BINDIR})

  # CLASSPATH holds the types jar, as for lcm-spy (its type database searches $CLASSPATH and java.class.path).
  add_test(NAME lab_lcmtypes_java
           COMMAND ${CMAKE_COMMAND} -E env CLASSPATH=${RMC_LCMTYPES_JAR}
                   ${Java_JAVA_EXECUTABLE} -Djava.awt.headless=true -cp ${RMC_LCM_JAR}:${java_check_dir}
                   RmcTypesCheck ${java_check_classes})
  add_test(NAME lab_rmc_spy_help COMMAND ${PROJECT_BINARY_DIR}/rmc-spy --help)
  set_tests_properties(lab_rmc_spy_help PROPERTIES PASS_REGULAR_EXPRESSION "lcm-spy")
else()
  message(STATUS "rmc: no JDK (javac, jar) or no ${RMC_LCM_JAR}: no Java message jar, no rmc-spy")
  add_test(NAME lab_lcmtypes_java
           COMMAND sh -c "echo 'skipped: no JDK (javac, jar) or no lcm.jar (liblcm-java) at configure time'; exit 77")
  set_tests_properties(lab_lcmtypes_java PROPERTIES SKIP_RETURN_CODE 77)
endif()
