find_package(GTest REQUIRED)
include(GoogleTest)

# Where the shared benchmark data lives; tests that need it fail when it is missing under CI=true.
set(COLAV_TEST_DEFINITIONS COLAV_SHARED_DIR="${COLAV_SHARED_DIR}"
    COLAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_library(colav_test_fixtures INTERFACE)
target_include_directories(colav_test_fixtures INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(colav_test_fixtures INTERFACE ${COLAV_TEST_DEFINITIONS})

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(link)
add_subdirectory(fuzz)
add_subdirectory(integration)
if(COLAV_BUILD_SIM)
  add_subdirectory(sim)
endif()
if(COLAV_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(COLAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(packaging)

# The format check (.ci/format): no C++ line over .clang-format's 100 columns.
add_test(NAME format.line_length COMMAND bash ${PROJECT_SOURCE_DIR}/.ci/format)
set_tests_properties(format.line_length PROPERTIES LABELS format)
