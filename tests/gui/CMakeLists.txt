# colav_gui_tests: the studio with QTest, offscreen.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
find_package(SDL2 CONFIG REQUIRED)

add_executable(colav_gui_tests studio_test.cpp)
set_target_properties(colav_gui_tests PROPERTIES AUTOMOC ON)
target_link_libraries(colav_gui_tests PRIVATE colav_gui colav_test_fixtures Qt6::Test SDL2::SDL2
                      colav_warnings)
target_compile_definitions(colav_gui_tests PRIVATE COLAV_STUDIO_EXE="$<TARGET_FILE:colav-studio>"
                           COLAV_ROBOT_EXE="$<TARGET_FILE:colav-robot>")
add_dependencies(colav_gui_tests colav-studio colav-robot)
add_test(NAME colav_gui_tests COMMAND colav_gui_tests)
set_tests_properties(colav_gui_tests PROPERTIES
  LABELS gui TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")
# Offscreen Qt wants a private runtime folder.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/xdg-runtime)
file(CHMOD ${CMAKE_BINARY_DIR}/xdg-runtime DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)

# colav_gui_map_tests: the map view and its layer list, with QTest, offscreen.
add_executable(colav_gui_map_tests map_test.cpp)
set_target_properties(colav_gui_map_tests PROPERTIES AUTOMOC ON)
target_link_libraries(colav_gui_map_tests PRIVATE colav_gui colav_test_fixtures Qt6::Test SDL2::SDL2
                      colav_warnings)
add_test(NAME colav_gui_map_tests COMMAND colav_gui_map_tests)
set_tests_properties(colav_gui_map_tests PROPERTIES
  LABELS gui TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")

# colav_gui_plots_tests: the Plots panel with QTest, offscreen.
add_executable(colav_gui_plots_tests plots_test.cpp)
set_target_properties(colav_gui_plots_tests PROPERTIES AUTOMOC ON)
target_link_libraries(colav_gui_plots_tests PRIVATE colav_gui Qt6::Test colav_warnings)
add_test(NAME colav_gui_plots_tests COMMAND colav_gui_plots_tests)
set_tests_properties(colav_gui_plots_tests PROPERTIES
  LABELS gui TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")

# colav_gui_motion_tests: the map's motion between cycles and the snapshots' size, offscreen.
add_executable(colav_gui_motion_tests motion_test.cpp)
set_target_properties(colav_gui_motion_tests PROPERTIES AUTOMOC ON)
target_link_libraries(colav_gui_motion_tests PRIVATE colav_gui colav_test_fixtures Qt6::Test colav_warnings)
add_test(NAME colav_gui_motion_tests COMMAND colav_gui_motion_tests)
set_tests_properties(colav_gui_motion_tests PROPERTIES
  LABELS gui TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")

# On the real xcb platform, in a private X session (Xvfb, openbox, D-Bus and the AT-SPI bus:
# tests/gui/e2e/xvfb_session.sh; .ci/setup installs what it needs).
# colav_gui_tests_xcb: the QTest studio tests again, on xcb instead of offscreen.
set(COLAV_XVFB_SESSION ${CMAKE_CURRENT_SOURCE_DIR}/e2e/xvfb_session.sh)
add_test(NAME colav_gui_tests_xcb COMMAND bash ${COLAV_XVFB_SESSION} $<TARGET_FILE:colav_gui_tests>)
set_tests_properties(colav_gui_tests_xcb PROPERTIES
  LABELS "gui;xcb" TIMEOUT 600
  ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")
# studio_e2e_atspi: colav-studio end to end as a person would, through the accessibility tree
# with real key and mouse events (tests/gui/e2e/studio_e2e.py); screenshots of failures go to
# e2e-artifacts/ in the build folder. Alone, so that its real-time waits are not starved.
add_test(NAME studio_e2e_atspi
  COMMAND bash ${COLAV_XVFB_SESSION} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/studio_e2e.py
          --studio $<TARGET_FILE:colav-studio> --robot $<TARGET_FILE:colav-robot>
          --artifacts ${CMAKE_BINARY_DIR}/e2e-artifacts)
set_tests_properties(studio_e2e_atspi PROPERTIES
  LABELS "gui;xcb;e2e" TIMEOUT 300 RUN_SERIAL TRUE
  ENVIRONMENT "COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")

# colav_gui_tune_tests: a tune's output opened in the studio (a small real tune made by
# colav-sim tune, and the BARN tune of tests/gui/data/tune_barn), damaged ones refused, and the
# live view's toggle; offscreen.
find_package(nlohmann_json 3 REQUIRED)
add_executable(colav_gui_tune_tests tune_live_test.cpp)
set_target_properties(colav_gui_tune_tests PROPERTIES AUTOMOC ON)
target_link_libraries(colav_gui_tune_tests PRIVATE colav_gui colav_io colav_test_fixtures Qt6::Test
                      nlohmann_json::nlohmann_json colav_warnings)
target_compile_definitions(colav_gui_tune_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>"
                           COLAV_STUDIO_EXE="$<TARGET_FILE:colav-studio>")
add_dependencies(colav_gui_tune_tests colav-sim colav-studio)
add_test(NAME colav_gui_tune_tests COMMAND colav_gui_tune_tests)
set_tests_properties(colav_gui_tune_tests PROPERTIES
  LABELS gui TIMEOUT 300
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime;COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")
# The studio's live view through the official Foxglove WebSocket client (tests/gui/
# check_studio_ws.mjs, with tests/mcap/node_modules): channels, scans at the laser's rate, a
# Twist that turns the robot through Planner::limit and its absence that stops it. ~8 s.
find_program(COLAV_NODE node)
if(COLAV_NODE)
  add_test(NAME LiveView.TheStudiosToggleServesItsDriveToAFoxgloveClient
           COMMAND ${COLAV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_studio_ws.mjs
                   $<TARGET_FILE:colav-studio> ${PROJECT_SOURCE_DIR}/resources/scenarios/empty_room.yaml)
  set_tests_properties(LiveView.TheStudiosToggleServesItsDriveToAFoxgloveClient PROPERTIES
                       LABELS gui TIMEOUT 90 SKIP_RETURN_CODE 77)
endif()
# studio_e2e_tune_live: File > Open tune… with the folder typed into the file dialog (the k_v box
# shows best.yaml's value, the Tune panel its header and plot; a folder that is no tune's: a
# message), and the Live view panel's toggle serving a client, with real X events through the
# accessibility tree (tests/gui/e2e/tune_live_e2e.py). About 40 s; alone, as studio_e2e_atspi.
add_test(NAME studio_e2e_tune_live
  COMMAND bash ${COLAV_XVFB_SESSION} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/tune_live_e2e.py
          --studio $<TARGET_FILE:colav-studio> --artifacts ${CMAKE_BINARY_DIR}/e2e-artifacts-tune-live)
set_tests_properties(studio_e2e_tune_live PROPERTIES
  LABELS "gui;xcb;e2e" TIMEOUT 240 RUN_SERIAL TRUE
  ENVIRONMENT "COLAV_RECORD_DIR=${CMAKE_BINARY_DIR}/test-recordings")
