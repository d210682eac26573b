# The libFuzzer targets (the link's decoder and the file readers), a project of their own so that
# they are built with clang (libFuzzer, ASan, UBSan) whatever compiler builds colav. The main build
# builds it as an external project (tests/fuzz/CMakeLists.txt), so the fuzz tests only run them.
# Only the sources the fuzzers need are compiled, into one library they share.
cmake_minimum_required(VERSION 3.20)
project(colav_fuzzers VERSION 0 LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT COLAV_SOURCE_DIR)
  message(FATAL_ERROR "-DCOLAV_SOURCE_DIR=... names colav's source tree")
endif()
set(src ${COLAV_SOURCE_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Bullet REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=all)
add_compile_options(-g -O1 -Wall -Wextra ${sanitize} -fsanitize=fuzzer-no-link)
# The main build's COLAV_WERROR (on in CI) holds here too: clang's warnings on our sources are
# errors, as GCC's are in the main build.
option(COLAV_WERROR "Treat warnings as errors" OFF)
if(COLAV_WERROR)
  add_compile_options(-Werror)
endif()
add_link_options(${sanitize} -fsanitize=fuzzer)

configure_file(${src}/core/include/colav/core/version.hpp.in
               ${CMAKE_BINARY_DIR}/generated/colav/core/version.hpp @ONLY)
# The recordings' schemas, embedded as the simulator's build does.
file(GLOB schema_files CONFIGURE_DEPENDS ${src}/resources/schemas/*/*.json)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/embedded_schemas.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${src}/resources/schemas -DOUT=${CMAKE_BINARY_DIR}/embedded_schemas.cpp
          -P ${src}/sim/embed_schemas.cmake
  DEPENDS ${schema_files} ${src}/sim/embed_schemas.cmake VERBATIM)
# CONFIGURE_DEPENDS: a warm build picks up a new core source (it missed jump_point_search.cpp).
file(GLOB core_sources CONFIGURE_DEPENDS
  ${src}/core/src/*.cpp ${src}/core/io/src/*.cpp ${src}/core/link/src/*.cpp)
add_library(colav_readers STATIC ${core_sources}
  ${src}/sim/src/scenario.cpp
  ${src}/sim/src/map_image.cpp
  ${src}/sim/src/recording.cpp
  ${src}/sim/src/mcap_chunked.cpp
  ${CMAKE_BINARY_DIR}/embedded_schemas.cpp
  ${src}/sim/src/report.cpp
  ${src}/sim/src/resources.cpp
  ${src}/sim/src/runner.cpp
  ${src}/sim/src/simulated_robot.cpp
  ${src}/sim/src/robot_model.cpp
  ${src}/sim/src/world.cpp
  ${src}/sim/src/laser.cpp)
target_include_directories(colav_readers PUBLIC
  ${src}/core/include ${src}/core/io/include ${src}/core/link/include ${src}/sim/include
  ${src}/sim/src ${CMAKE_BINARY_DIR}/generated)
target_include_directories(colav_readers SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_compile_definitions(colav_readers PRIVATE COLAV_RESOURCE_DIR="${src}/resources"
                           COLAV_SOURCE_LOGS_DIR="${CMAKE_BINARY_DIR}/logs")
target_link_libraries(colav_readers PUBLIC Eigen3::Eigen yaml-cpp ZLIB::ZLIB PNG::PNG
                      nlohmann_json::nlohmann_json OpenSSL::Crypto PkgConfig::ZSTD ${BULLET_COLLISION_LIBRARY}
                      ${BULLET_MATH_LIBRARY})

foreach(fuzzer decode scenario params map_image carmen movingai recording)
  add_executable(${fuzzer}_fuzzer ${src}/tests/fuzz/${fuzzer}_fuzzer.cpp)
  target_link_libraries(${fuzzer}_fuzzer PRIVATE colav_readers)
endforeach()
