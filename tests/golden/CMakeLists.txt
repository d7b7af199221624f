# The outputs of `ite` kept from before the library-first move (issue 15), checked byte for byte
# (timings aside): maps, stats, traces, session logs, experiment CSVs. tests/golden/golden.py.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(_skip "")
if(NOT ITE_WITH_MUJOCO)
  set(_skip --skip map_mjcf --skip adapt_mjcf)
endif()
add_test(NAME golden_outputs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/golden.py check
                 --ite $<TARGET_FILE:ite> --data ${PROJECT_SOURCE_DIR}/data ${_skip}
                 ${CMAKE_CURRENT_SOURCE_DIR}/expected)
set_tests_properties(golden_outputs PROPERTIES LABELS "integration;slow" TIMEOUT 2400)
