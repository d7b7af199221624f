ite_add_test(NAME cli_test SOURCES eval_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(cli_test ite)
ite_add_test(NAME map_cli_test SOURCES map_cli_test.cpp LIBS ite::io nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(map_cli_test ite)
ite_add_test(NAME adapt_cli_test SOURCES adapt_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json
             LABELS integration)
add_dependencies(adapt_cli_test ite)
ite_add_test(NAME adapt_external_test SOURCES adapt_external_test.cpp
             LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(adapt_external_test ite)
if(ITE_WITH_MUJOCO)
  ite_add_test(NAME mujoco_cli_test SOURCES mujoco_cli_test.cpp
               LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(mujoco_cli_test ite)
endif()
