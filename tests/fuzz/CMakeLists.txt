# The link's decoder under libFuzzer, ASan and UBSan: built with clang whatever the project's
# compiler is, seeded with valid datagrams, and run for a bounded number of inputs as a test.
add_executable(link_corpus link_corpus.cpp)
target_link_libraries(link_corpus PRIVATE colav_link colav_warnings)
find_program(COLAV_CLANGXX clang++)
if(COLAV_CLANGXX)
  add_test(NAME link.fuzz_decoder
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work $<TARGET_FILE:link_corpus> 200000)
  set_tests_properties(link.fuzz_decoder PROPERTIES LABELS link TIMEOUT 900
                       PASS_REGULAR_EXPRESSION "Done 200000 runs"
                       FAIL_REGULAR_EXPRESSION "ERROR: |runtime error|SUMMARY: ")

  # The file readers' fuzzers: built once by a fixture (a project of their own, with clang, from
  # only the sources they need), then each run for 100,000 inputs on the bundled files.
  set(reader_work ${CMAKE_CURRENT_BINARY_DIR}/readers)
  add_test(NAME io.fuzz_build
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_reader_fuzzers.sh ${PROJECT_SOURCE_DIR}
                   ${reader_work})
  set_tests_properties(io.fuzz_build PROPERTIES LABELS io TIMEOUT 1800
                       FIXTURES_SETUP reader_fuzzers)
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
  set(res ${PROJECT_SOURCE_DIR}/resources)
  set(simdata ${PROJECT_SOURCE_DIR}/tests/sim/data)
  # name, largest input, seed files and folders
  set(fuzz_scenario 8192 ${res}/scenarios ${res}/scenarios/hard ${simdata}/example.yaml
      ${simdata}/minimal.yaml)
  set(fuzz_params 8192 ${res}/params)
  set(fuzz_map_image 32768 ${res}/scenarios/maps ${simdata}/tiny.pgm ${simdata}/tiny.png
      ${seeds}/map_image)
  set(fuzz_carmen 16384 ${seeds}/carmen)
  set(fuzz_movingai 8192 ${seeds}/movingai)
  set(fuzz_recording 32768 ${seeds}/recording)
  foreach(reader scenario params map_image carmen movingai recording)
    add_test(NAME io.fuzz_${reader}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_reader_fuzzer.sh ${reader_work} ${reader}
                     100000 ${fuzz_${reader}})
    set_tests_properties(io.fuzz_${reader} PROPERTIES LABELS io TIMEOUT 900
                         FIXTURES_REQUIRED reader_fuzzers
                         PASS_REGULAR_EXPRESSION "Done 100000 runs"
                         FAIL_REGULAR_EXPRESSION "ERROR: |runtime error|SUMMARY: ")
  endforeach()
else()
  message(WARNING "clang++ not found: the link decoder's and the readers' fuzz tests are not built")
endif()
