# The link's decoder and the file readers under libFuzzer, ASan and UBSan. The fuzzers are a
# project of their own (fuzzers/), built with clang whatever the project's compiler is, as part of
# the main build (an external project), and each runs as a test for a bounded number of inputs.
add_executable(link_corpus link_corpus.cpp)
target_link_libraries(link_corpus PRIVATE colav_link colav_warnings)
find_program(COLAV_CLANGXX clang++)
option(COLAV_BUILD_FUZZERS "Build the libFuzzer targets with clang and run them as tests" ON)
if(COLAV_CLANGXX AND COLAV_BUILD_FUZZERS)
  include(ExternalProject)
  set(fuzz_build ${CMAKE_CURRENT_BINARY_DIR}/fuzzers)
  ExternalProject_Add(colav_fuzzers
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzzers
    BINARY_DIR ${fuzz_build}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${COLAV_CLANGXX} -DCMAKE_BUILD_TYPE=None
               -DCOLAV_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCOLAV_WERROR=${COLAV_WERROR}
               -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)

  add_test(NAME link.fuzz_decoder
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzz_build}/decode_fuzzer
                   ${CMAKE_CURRENT_BINARY_DIR}/work $<TARGET_FILE:link_corpus> 200000)
  set_tests_properties(link.fuzz_decoder PROPERTIES LABELS link TIMEOUT 900
                       PASS_REGULAR_EXPRESSION "Done 200000 runs"
                       FAIL_REGULAR_EXPRESSION "ERROR: |runtime error|SUMMARY: ")

  # The file readers' fuzzers, each run for 100,000 inputs on the bundled files.
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
  set(res ${PROJECT_SOURCE_DIR}/resources)
  set(simdata ${PROJECT_SOURCE_DIR}/tests/sim/data)
  # name, largest input, seed files and folders
  set(fuzz_scenario 8192 ${res}/scenarios ${res}/scenarios/people ${res}/scenarios/dynabarn
      ${simdata}/example.yaml
      ${simdata}/minimal.yaml)
  set(fuzz_params 8192 ${res}/params)
  set(fuzz_map_image 32768 ${res}/scenarios/maps ${simdata}/tiny.pgm ${simdata}/tiny.png
      ${seeds}/map_image)
  set(fuzz_carmen 16384 ${seeds}/carmen)
  set(fuzz_movingai 8192 ${seeds}/movingai)
  set(fuzz_recording 32768 ${seeds}/recording)
  foreach(reader scenario params map_image carmen movingai recording)
    add_test(NAME io.fuzz_${reader}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_reader_fuzzer.sh ${fuzz_build}
                     ${CMAKE_CURRENT_BINARY_DIR}/work ${reader} 100000 ${fuzz_${reader}})
    set_tests_properties(io.fuzz_${reader} PROPERTIES LABELS io TIMEOUT 900
                         PASS_REGULAR_EXPRESSION "Done 100000 runs"
                         FAIL_REGULAR_EXPRESSION "ERROR: |runtime error|SUMMARY: ")
  endforeach()
elseif(COLAV_BUILD_FUZZERS)
  message(WARNING "clang++ not found: the link decoder's and the readers' fuzz tests are not built")
endif()
