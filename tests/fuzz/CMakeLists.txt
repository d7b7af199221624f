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
# the parser alone (the hexapod library needs a physics engine, which the fuzz preset leaves out)
ite_add_fuzzer(fuzz_hexapod_params ite::core fmt::fmt)
target_sources(fuzz_hexapod_params PRIVATE ${PROJECT_SOURCE_DIR}/src/ite/robots/hexapod/params_io.cpp)
