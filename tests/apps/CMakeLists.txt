ite_add_test(NAME cli_test SOURCES eval_cli_test.cpp LIBS ite::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(cli_test ite)
