cmake_minimum_required(VERSION 3.22)

# The one place the version number lives; every program reports it through colav/core/version.hpp.
project(colav VERSION 0.1.0 DESCRIPTION "Laser-based collision avoidance for mobile robots"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COLAV_BUILD_SIM "Build the simulator and the colav-sim runner" ON)
option(COLAV_BUILD_GUI "Build the Qt studio, colav-studio (needs COLAV_BUILD_SIM)" ON)
option(COLAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COLAV_BUILD_BENCHMARKS "Build colav-bench (Google Benchmark)" ON)
set(COLAV_SANITIZE OFF CACHE STRING
    "Sanitizers to build with: OFF, ON (AddressSanitizer and UndefinedBehaviorSanitizer) or thread")
set_property(CACHE COLAV_SANITIZE PROPERTY STRINGS OFF ON thread)
# Warnings are errors in CI (CI=true, as CI services set it for .ci/run); elsewhere they are not
# unless asked, so a newer compiler's new warning does not stop a user's build.
if("$ENV{CI}" STREQUAL "true")
  set(colav_werror_default ON)
else()
  set(colav_werror_default OFF)
endif()
option(COLAV_WERROR "Treat warnings as errors (default: ON when the environment has CI=true)"
       ${colav_werror_default})
set(COLAV_SHARED_DIR "${CMAKE_SOURCE_DIR}/tests/data" CACHE PATH
    "Folder holding the benchmark data's benchmarks/ (default: the copy in tests/data)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

add_library(colav_warnings INTERFACE)
target_compile_options(colav_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
                       $<$<BOOL:${COLAV_WERROR}>:-Werror>)
# Known false positives of GCC inside the standard library, still printed but not errors:
if(COLAV_WERROR AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  if(CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 at -O2 sees an overlapping memcpy in <string>'s basic_string::_M_replace inlined into
    # a string's assignment or insert (GCC bugs 105329 and 105651, fixed in GCC 13).
    target_compile_options(colav_warnings INTERFACE -Wno-error=restrict)
  endif()
  if(COLAV_SANITIZE AND NOT COLAV_SANITIZE STREQUAL "thread")
    # Under -fsanitize=address GCC's flow analysis loses track of values inside <regex>'s
    # executor and warns that they may be used uninitialised; they are not.
    target_compile_options(colav_warnings INTERFACE -Wno-error=maybe-uninitialized)
  endif()
  if(COLAV_SANITIZE STREQUAL "thread")
    # GCC says ThreadSanitizer does not model std::atomic_thread_fence, which standalone Asio's
    # fenced blocks use (the live view's server): a note on TSan's reach, not on our code.
    target_compile_options(colav_warnings INTERFACE -Wno-error=tsan)
  endif()
endif()

if(COLAV_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(COLAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

configure_file(core/include/colav/core/version.hpp.in
               "${CMAKE_BINARY_DIR}/generated/colav/core/version.hpp" @ONLY)

add_subdirectory(core)
if(COLAV_BUILD_SIM)
  add_subdirectory(sim)
endif()
if(COLAV_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(COLAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Install rules, the CMake package config of colav::link and the Debian package (CPack).
add_subdirectory(packaging)
