# libFuzzer targets, one per input parser (the `fuzz` preset: clang, ASan + UBSan). Run one with
#   build/fuzz/tests/fuzz/fuzz_map_reader -max_total_time=60 tests/fuzz/corpus/map_reader
# (a copy of the corpus directory keeps the committed seeds unchanged).
#
# Outside the fuzz preset the same targets are linked with replay_main.cpp and ctest replays
# their committed corpus (test fuzz_corpus.NAME, label unit): in the release build and under the
# sanitize preset's ASan + UBSan, every input the campaigns kept runs with every test run.
function(ite_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} ite_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  if(ITE_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name} PRIVATE replay_main.cpp)
    string(REPLACE "fuzz_" "" corpus ${name})
    add_test(NAME fuzz_corpus.${corpus}
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
    set_tests_properties(fuzz_corpus.${corpus} PROPERTIES LABELS unit
                         PASS_REGULAR_EXPRESSION "inputs replayed, no crash")
  endif()
endfunction()

ite_add_fuzzer(fuzz_number ite::core)
ite_add_fuzzer(fuzz_map_reader ite::io)
ite_add_fuzzer(fuzz_ite2015 ite::io)
ite_add_fuzzer(fuzz_robot_reply ite::adapt)
ite_add_fuzzer(fuzz_session_log ite::adapt)
ite_add_fuzzer(fuzz_csv ite::io)
ite_add_fuzzer(fuzz_genome_text ite::core)
if(TARGET ite::hexapod)  # the hexapod needs ODE
  # every TOML config reader: the hexapod's and the arm's map configs, an MJCF robot's config
  # (the MJCF robot's reader alone: the fuzz preset builds no MuJoCo)
  ite_add_fuzzer(fuzz_toml_config ite::hexapod ite::arm fmt::fmt)
  target_sources(fuzz_toml_config PRIVATE
                 ${PROJECT_SOURCE_DIR}/src/ite/robots/mjcf/robot_config.cpp)
endif()
# the parser alone
ite_add_fuzzer(fuzz_hexapod_params ite::core fmt::fmt)
target_sources(fuzz_hexapod_params PRIVATE ${PROJECT_SOURCE_DIR}/src/ite/robots/hexapod/params_io.cpp)
