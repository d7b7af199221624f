add_executable(ite main.cpp eval_command.cpp)
target_include_directories(ite PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ite PRIVATE ite::core ite_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      Threads::Threads)
if(ITE_WITH_ODE)
  target_link_libraries(ite PRIVATE ite::hexapod)
  target_compile_definitions(ite PRIVATE ITE_WITH_ODE=1)
endif()
# the CLI lands at build/<preset>/ite
set_target_properties(ite PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
