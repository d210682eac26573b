# colav_gui: the studio's widgets and the simulation controller (a library, so QTest can drive
# them), and colav-studio, the program.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Svg Charts)
find_package(CLI11 CONFIG REQUIRED)
find_package(SDL2 CONFIG REQUIRED)

add_library(colav_gui STATIC
  src/sim_controller.cpp
  src/map_view.cpp
  src/param_panel.cpp
  src/main_window.cpp
  src/script.cpp
  src/joystick_pad.cpp
  src/plots_panel.cpp
  src/gamepad.cpp
  src/connection_panel.cpp
  src/timeline.cpp
)
set_target_properties(colav_gui PROPERTIES AUTOMOC ON)
target_include_directories(colav_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(colav_gui
  PUBLIC colav_sim colav_core Qt6::Widgets Qt6::Svg Qt6::Charts
  PRIVATE colav_io SDL2::SDL2 colav_warnings)

add_executable(colav-studio app/colav_studio_main.cpp)
target_link_libraries(colav-studio PRIVATE colav_gui colav_core CLI11::CLI11 colav_warnings)
