find_package(GTest REQUIRED)
include(GoogleTest)

# ite_add_test(NAME name SOURCES ... LIBS ... LABELS ...): one GoogleTest executable, its tests
# discovered into ctest with the given labels (unit, integration, slow).
function(ite_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
                        ite_warnings)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${T_NAME} PRIVATE
    ITE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    $<$<TARGET_EXISTS:ite>:ITE_CLI_PATH="$<TARGET_FILE:ite>">)
  gtest_discover_tests(${T_NAME} TEST_PREFIX "${T_NAME}." PROPERTIES LABELS "${T_LABELS}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
foreach(module qd gp adapt)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT ${module} IN_LIST ITE_EXCLUDE)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(robots/arm)  # no physics engine
add_subdirectory(run)  # on the arm: no physics engine
add_subdirectory(experiments)
if(ITE_WITH_ODE)
  add_subdirectory(sim)
  add_subdirectory(robots)
  add_subdirectory(apps)
  add_subdirectory(golden)  # outputs kept from before issue 15's move, checked after it
endif()
