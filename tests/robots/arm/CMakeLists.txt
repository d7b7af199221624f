ite_add_test(NAME arm_test SOURCES arm_test.cpp evaluator_test.cpp robot_test.cpp
             LIBS ite::arm ite::robots LABELS unit)
ite_add_test(NAME arm_integration_test SOURCES arm_map_test.cpp arm_adapt_test.cpp
             LIBS ite::arm Threads::Threads LABELS integration)
# the shipped arm map (robot_test: the adaptation session)
target_compile_definitions(arm_test PRIVATE ITE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
