ite_add_test(NAME cli_test SOURCES eval_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(cli_test ite)
ite_add_test(NAME map_cli_test SOURCES map_cli_test.cpp LIBS ite::io nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(map_cli_test ite)
target_compile_definitions(map_cli_test PRIVATE ITE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ite_add_test(NAME adapt_cli_test SOURCES adapt_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(adapt_cli_test ite)
ite_add_test(NAME adapt_external_test SOURCES adapt_external_test.cpp
             LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(adapt_external_test ite)
ite_add_test(NAME plot_cli_test SOURCES plot_cli_test.cpp LIBS ite::core LABELS integration)
add_dependencies(plot_cli_test ite)
target_compile_definitions(plot_cli_test PRIVATE ITE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
if(ITE_WITH_RENDER)
  ite_add_test(NAME render_cli_test SOURCES render_cli_test.cpp LIBS ite::core LABELS integration)
  add_dependencies(render_cli_test ite)
  target_compile_definitions(render_cli_test PRIVATE ITE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  if(ITE_WITH_MUJOCO)
    target_compile_definitions(render_cli_test PRIVATE ITE_WITH_MUJOCO=1)
  endif()
endif()
ite_add_test(NAME experiment_cli_test SOURCES experiment_cli_test.cpp
             LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(experiment_cli_test ite)
ite_add_test(NAME arm_cli_test SOURCES arm_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(arm_cli_test ite)
target_compile_definitions(arm_cli_test PRIVATE ITE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(ITE_WITH_MUJOCO)
  ite_add_test(NAME mujoco_cli_test SOURCES mujoco_cli_test.cpp
               LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(mujoco_cli_test ite)
endif()
ite_add_test(NAME robustness_cli_test SOURCES robustness_cli_test.cpp
             LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(robustness_cli_test ite)
