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
else()
  message(WARNING "clang++ not found: the link decoder's fuzz test is not built")
endif()
