# Installation and the Debian package.
#
#   cmake --install build --prefix /usr/local    install the programs, data and robot-side library
#   cmake --build build --target package         build/packages/colav_<version>_<arch>.deb
#
# What lands where (relative to the prefix):
#   bin/                      colav-studio, colav-sim, colav-robot, colav-bench
#   share/colav/              the scenario suite (scenarios/) and parameter files (params/),
#                             found by the programs beside their bin/ (sim/src/resources.cpp)
#   include/colav/link/       the robot side's headers; lib/libcolav_link.a
#   lib/cmake/colav/          the CMake package: find_package(colav) gives colav::link
#                             (lib/ is GNUInstallDirs' LIBDIR: lib/<arch> for a /usr prefix
#                             configured as such, lib/ otherwise, as in the package)
#   share/applications/, share/icons/, share/metainfo/   the studio's desktop entry, icon, AppStream
#   share/doc/colav/          README (and its pictures), changelog, licence, the protocol, the
#                             guide, the example robot
#   share/man/man1/           a manual page for each program, from its --help (help2man)
include(CMakePackageConfigHelpers)

set(COLAV_APP_ID "io.github.colav.Studio")
set(COLAV_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/colav")
set(COLAV_DOC_DIR "${CMAKE_INSTALL_DATADIR}/doc/colav")

# Programs (those this configuration builds).
foreach(program colav-studio colav-sim colav-robot colav-bench)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  else()
    message(STATUS "colav: ${program} is not built in this configuration and will not be installed")
  endif()
endforeach()

# Manual pages, made at install time by help2man from each program's --help.
find_program(COLAV_HELP2MAN help2man)
set(colav-studio_summary "the colav studio: tune the collision avoidance, drive a robot")
set(colav-sim_summary "run the colav planner on scenarios, batches, recordings and benchmarks")
set(colav-sim_subcommands demo run batch replan export params pathfind)
set(colav-robot_summary "a simulated robot on the colav UDP link")
set(colav-bench_summary "timings of the colav planner and its parts")
if(COLAV_HELP2MAN)
  foreach(program colav-studio colav-sim colav-robot colav-bench)
    if(TARGET ${program})
      install(CODE "
        set(COLAV_MAN_HELP2MAN \"${COLAV_HELP2MAN}\")
        set(COLAV_MAN_PROGRAM \"$<TARGET_FILE:${program}>\")
        set(COLAV_MAN_NAME ${program})
        set(COLAV_MAN_SUMMARY \"${${program}_summary}\")
        set(COLAV_MAN_SUBCOMMANDS \"${${program}_subcommands}\")
        set(COLAV_MAN_DIR \"${CMAKE_INSTALL_MANDIR}\")
        set(COLAV_MAN_DATA \"${CMAKE_INSTALL_DATADIR}\")
        set(COLAV_MAN_WORK \"${CMAKE_CURRENT_BINARY_DIR}\")
        include(\"${CMAKE_CURRENT_SOURCE_DIR}/man_page.cmake\")")
    endif()
  endforeach()
else()
  message(STATUS "colav: help2man not found; no manual pages will be installed")
endif()

# Data.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/resources/scenarios" "${PROJECT_SOURCE_DIR}/resources/params"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/colav")

# The robot-side library and its CMake package.
install(TARGETS colav_link EXPORT colavTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/core/link/include/colav"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(EXPORT colavTargets NAMESPACE colav:: DESTINATION ${COLAV_CMAKE_DIR})
configure_package_config_file(colavConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/colavConfig.cmake"
                              INSTALL_DESTINATION ${COLAV_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/colavConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/colavConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/colavConfigVersion.cmake"
        DESTINATION ${COLAV_CMAKE_DIR})

# The desktop: entry, icon, AppStream metainfo.
if(TARGET colav-studio)
  install(FILES ${COLAV_APP_ID}.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES "${PROJECT_SOURCE_DIR}/resources/icons/${COLAV_APP_ID}.svg" DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  install(FILES ${COLAV_APP_ID}.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
endif()

# Documentation.
install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/CHANGELOG.md"
              "${PROJECT_SOURCE_DIR}/core/link/PROTOCOL.md"
        DESTINATION ${COLAV_DOC_DIR})
install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION ${COLAV_DOC_DIR} RENAME copyright)
# Debian's form of the release history (changelog.gz), beside CHANGELOG.md.
add_custom_command(OUTPUT changelog.gz
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/changelog.Debian changelog
                   COMMAND gzip -n -9 -f changelog
                   DEPENDS changelog.Debian VERBATIM)
add_custom_target(colav_debian_changelog ALL DEPENDS changelog.gz)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/changelog.gz" DESTINATION ${COLAV_DOC_DIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/resources/guide/" DESTINATION ${COLAV_DOC_DIR}/guide
        FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "scripts" EXCLUDE)
# The README's pictures, where its links look for them.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/resources/screenshots"
        DESTINATION ${COLAV_DOC_DIR}/resources FILES_MATCHING PATTERN "*.png")
install(DIRECTORY example_robot DESTINATION ${COLAV_DOC_DIR})
# The algorithm as implemented, where the README's link looks for it.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs" DESTINATION ${COLAV_DOC_DIR} FILES_MATCHING PATTERN "*.md")

# The Debian package (cpack -G DEB). Its dependencies come from the programs' shared libraries
# (dpkg-shlibdeps), plus what they load at run time: Qt's platform plugins (xcb, offscreen).
set(COLAV_PACKAGE_CONTACT "colav developers <colav@example.org>" CACHE STRING
    "The Debian package's maintainer (name <address>)")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME colav)
set(CPACK_PACKAGE_VENDOR "the colav developers")
set(CPACK_PACKAGE_CONTACT "${COLAV_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "laser-based collision avoidance for mobile robots")
# One string (CONCAT): a list would lose the text's semicolons.
string(CONCAT CPACK_PACKAGE_DESCRIPTION
    "colav plans a mobile robot's motion from its 360-degree laser scan, every\n"
    "cycle: an occupancy grid of speed-dependent ellipses, A* with path reuse and\n"
    "smoothing, and a search over accelerations for the fastest command the robot\n"
    "can still brake from.\n"
    "The package has colav-studio, a Qt desktop tool to tune the planner and to\n"
    "drive a robot remotely over UDP; colav-sim, the headless runner for scenarios\n"
    "and batches; colav-robot, a simulated robot on the link; colav-bench; the\n"
    "scenario suite; and the robot side of the link (the protocol codec and the\n"
    "watchdog) as a static library with a CMake package, find_package(colav).")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY "${CMAKE_BINARY_DIR}/packages")
set(CPACK_STRIP_FILES ON)
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins")
# A robot's project that links colav::link needs libcrypto's and zlib's development files.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fonts-dejavu-core, libssl-dev, zlib1g-dev")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, g++")
include(CPack)
