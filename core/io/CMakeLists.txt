# colav_io: readers of files (parameter files in YAML, CARMEN logs, MovingAI maps) and the
# parameter reference (Markdown, from the parameter table).
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
add_library(colav_io
  src/params_file.cpp
  src/carmen_log.cpp
  src/movingai.cpp
  src/mcap.cpp
  src/param_reference.cpp
  src/read_file.cpp
  src/yaml_document.cpp
  src/yaml_reader.cpp
)
add_library(colav::io ALIAS colav_io)
target_include_directories(colav_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(colav_io PUBLIC colav_core PRIVATE yaml-cpp ZLIB::ZLIB colav_warnings)
