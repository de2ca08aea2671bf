# fuzz_inputs: cut and mutated inputs of every kind against the real binary
# (tests/fuzz/fuzz_inputs.cc); tools/fuzz.sh runs its long form
add_executable(fuzz_inputs fuzz_inputs.cc)
target_link_libraries(fuzz_inputs PRIVATE colonsim_nn)
add_dependencies(fuzz_inputs colonsim)
# a case may take 2 s; under the sanitizers everything runs several times slower
if(COLONSIM_SANITIZE)
  set(COLONSIM_FUZZ_CASE_S 10)
  set(COLONSIM_FUZZ_TEST_S 1200)
else()
  set(COLONSIM_FUZZ_CASE_S 2)
  set(COLONSIM_FUZZ_TEST_S 300)  # about 35 s of CPU; the rest is room for a busy machine
endif()
add_test(NAME fuzz_inputs
         COMMAND fuzz_inputs --colonsim $<TARGET_FILE:colonsim> --work ${CMAKE_CURRENT_BINARY_DIR}/work
                 --timeout-s ${COLONSIM_FUZZ_CASE_S})
set_tests_properties(fuzz_inputs PROPERTIES TIMEOUT ${COLONSIM_FUZZ_TEST_S})
# Ctrl-C / SIGTERM: every phase ends within 2 s, keeping what is finished
add_test(NAME stop_signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_test.sh $<TARGET_FILE:colonsim>)
set_tests_properties(stop_signals PROPERTIES TIMEOUT 60)
