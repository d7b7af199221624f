# libFuzzer targets, one per input parser (the `fuzz` preset: clang, ASan + UBSan). Run one with
#   build/fuzz/tests/fuzz/fuzz_map_reader -max_total_time=60 tests/fuzz/corpus/map_reader
# (a copy of the corpus directory keeps the committed seeds unchanged).
function(ite_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} ite_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

ite_add_fuzzer(fuzz_number ite::core)
ite_add_fuzzer(fuzz_map_reader ite::io)
ite_add_fuzzer(fuzz_ite2015 ite::io)
ite_add_fuzzer(fuzz_robot_reply ite::adapt)
ite_add_fuzzer(fuzz_session_log ite::adapt)
ite_add_fuzzer(fuzz_csv ite::io)
ite_add_fuzzer(fuzz_genome_text ite::core)
# every TOML config reader: the hexapod's and the arm's map configs, an MJCF robot's config (the
# MJCF robot's reader alone: the fuzz preset builds no MuJoCo)
ite_add_fuzzer(fuzz_toml_config ite::hexapod ite::arm fmt::fmt)
target_sources(fuzz_toml_config PRIVATE ${PROJECT_SOURCE_DIR}/src/ite/robots/mjcf/robot_config.cpp)
# the parser alone
ite_add_fuzzer(fuzz_hexapod_params ite::core fmt::fmt)
target_sources(fuzz_hexapod_params PRIVATE ${PROJECT_SOURCE_DIR}/src/ite/robots/hexapod/params_io.cpp)
