# C++ programs that use only the library (issue 15): built by the default build, run by ctest.
# ite_add_example(NAME name SOURCES ... LIBS ... ARGS ... [EXPECT regex min max ...] [FILES ...]):
# the program, and a ctest that runs it with ARGS (check_example.cmake): it must exit with 0,
# print for each EXPECT triple a line matching the regex whose group 1 is a number in
# [min, max], and write FILES. The word EXAMPLE_DIR in ARGS and FILES stands for a folder of the
# build tree emptied before. No '|' in the arguments.
function(ite_add_example)
  cmake_parse_arguments(E "" "NAME" "SOURCES;LIBS;ARGS;EXPECT;FILES" ${ARGN})
  add_executable(${E_NAME} ${E_SOURCES})
  target_link_libraries(${E_NAME} PRIVATE ${E_LIBS} ite_warnings)
  if(ITE_BUILD_TESTS)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/${E_NAME}_run)
    list(TRANSFORM E_ARGS REPLACE "^EXAMPLE_DIR" "${dir}")
    list(TRANSFORM E_FILES REPLACE "^EXAMPLE_DIR" "${dir}")
    list(JOIN E_ARGS "|" args)
    list(JOIN E_FILES "|" files)
    list(JOIN E_EXPECT "|" expect)
    add_test(NAME example_${E_NAME}_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
    add_test(NAME example_${E_NAME}
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${E_NAME}> "-DARGS=${args}"
                     "-DEXPECT=${expect}" "-DFILES=${files}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_example.cmake)
    set_tests_properties(example_${E_NAME}_clean PROPERTIES FIXTURES_SETUP ${E_NAME}_dir
                         LABELS "unit;example")
    set_tests_properties(example_${E_NAME} PROPERTIES FIXTURES_REQUIRED ${E_NAME}_dir
                         LABELS "unit;example")
  endif()
endfunction()

# the arm's map (no physics engine: every preset): coverage after 20,000 evaluations
ite_add_example(NAME arm_map SOURCES arm_map.cpp LIBS ite::run ite::robots
                ARGS EXAMPLE_DIR 20000 EXPECT "coverage ([0-9.]+)%\\), best" 40 100
                FILES EXAMPLE_DIR/map.toml EXAMPLE_DIR/stats.csv EXAMPLE_DIR/config.toml)
# the arm's map, then the arm with joint 5 stuck at 45 degrees trying to reach a target within
# 5 cm in 30 trials. Not every map gets there: over map seeds 1-10 (60,000 evaluations each),
# 8 did, the other two ended at 5.7 and 6.3 cm; the bound checked is 8 cm
ite_add_example(NAME arm_adapt SOURCES arm_adapt.cpp LIBS ite::run ite::robots
                ARGS EXAMPLE_DIR 60000 30 EXPECT "best ([0-9.]+) m from the target" 0 0.08
                FILES EXAMPLE_DIR/map.toml)
# a robot of one's own (a toy with a closed-form fitness) in run::MapRun: every cell found, and
# each cell's best at the optimum of its genes (k/20: z misses x*y by at most 0.025)
ite_add_example(NAME custom_robot_map SOURCES custom_robot_map.cpp LIBS ite::run
                ARGS EXAMPLE_DIR 20000
                EXPECT "coverage ([0-9.]+)%" 100 100 "worst elite (-?[0-9.]+)" -0.000625 0
                FILES EXAMPLE_DIR/map.toml EXAMPLE_DIR/stats.csv)
if(ITE_WITH_ODE)
  # the hexapod with leg 3 missing adapting with the shipped map (ODE): the walk found beats the
  # reference gait by 50 cm at least
  ite_add_example(NAME hexapod_adapt SOURCES hexapod_adapt.cpp
                  LIBS ite::run ite::robots ite::hexapod
                  ARGS ${PROJECT_SOURCE_DIR}/data/maps/hexapod_duty 20
                  EXPECT "gain (-?[0-9.]+) m" 0.5 3)
endif()
