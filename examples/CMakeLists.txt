# C++ programs that use only the library (issue 15): built by the default build, run by ctest.
# ite_add_example(NAME name SOURCES ... LIBS ... ARGS ...): the program, and a ctest that runs it
# with ARGS, where the word EXAMPLE_DIR stands for a folder of the build tree emptied before.
function(ite_add_example)
  cmake_parse_arguments(E "" "NAME" "SOURCES;LIBS;ARGS" ${ARGN})
  add_executable(${E_NAME} ${E_SOURCES})
  target_link_libraries(${E_NAME} PRIVATE ${E_LIBS} ite_warnings)
  if(ITE_BUILD_TESTS)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/${E_NAME}_run)
    list(TRANSFORM E_ARGS REPLACE "^EXAMPLE_DIR$" "${dir}")
    add_test(NAME example_${E_NAME}_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
    add_test(NAME example_${E_NAME} COMMAND ${E_NAME} ${E_ARGS})
    set_tests_properties(example_${E_NAME}_clean PROPERTIES FIXTURES_SETUP ${E_NAME}_dir
                         LABELS "unit;example")
    set_tests_properties(example_${E_NAME} PROPERTIES FIXTURES_REQUIRED ${E_NAME}_dir
                         LABELS "unit;example")
  endif()
endfunction()

# the arm's map (no physics engine: every preset)
ite_add_example(NAME arm_map SOURCES arm_map.cpp LIBS ite::run ite::robots
                ARGS EXAMPLE_DIR 20000)
if(ITE_WITH_ODE)
  # the hexapod adapting to a missing leg with the shipped map (ODE)
  ite_add_example(NAME hexapod_adapt SOURCES hexapod_adapt.cpp
                  LIBS ite::run ite::robots ite::hexapod ARGS ${PROJECT_SOURCE_DIR}/data/maps/hexapod_duty 5)
endif()
