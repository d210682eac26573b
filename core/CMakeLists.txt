# colav_core: the planner. Eigen and the standard library only.
add_library(colav_core
  src/types.cpp
  src/params.cpp
  src/geometry.cpp
  src/occupancy_grid.cpp
  src/grid_builder.cpp
  src/hit_memory.cpp
  src/grid_astar.cpp
  src/jump_point_search.cpp
  src/grid_lines.cpp
  src/path_reuse.cpp
  src/path_smoother.cpp
  src/triangle.cpp
  src/motion_search.cpp
  src/footprint_check.cpp
  src/escape.cpp
  src/wedge_guard.cpp
  src/input_check.cpp
  src/safety_filter.cpp
  src/prediction.cpp
  src/evasion.cpp
  src/progress_watch.cpp
  src/tracker.cpp
  src/planner.cpp
)
add_library(colav::core ALIAS colav_core)
target_include_directories(colav_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
target_link_libraries(colav_core PUBLIC Eigen3::Eigen PRIVATE colav_warnings)

add_subdirectory(io)
add_subdirectory(link)
