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
