if(NOT ITE_WITH_ODE)
  return()  # the CLI drives the simulated robots
endif()
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED)
add_executable(ite main.cpp eval_command.cpp map_command.cpp distributed.cpp
               adapt_command.cpp python_figures.cpp plot_command.cpp hexapod_experiments.cpp
               arm_commands.cpp arm_experiment.cpp physics_option.cpp map_run.cpp
               cli_checks.cpp)
target_include_directories(ite PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(ite PRIVATE ITE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                          ITE_SOURCE_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
target_link_libraries(ite PRIVATE ite::core ite::qd ite::io ite::adapt ite::run ite::robots ite::experiments ite::hexapod ite::arm $<TARGET_NAME_IF_EXISTS:ite::mjcf_robot> ite_warnings CLI11::CLI11
                      fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus MPI::MPI_CXX
                      Threads::Threads)
if(ITE_WITH_RENDER)
  target_sources(ite PRIVATE render_command.cpp video.cpp)
  target_link_libraries(ite PRIVATE ite::render)
  target_compile_definitions(ite PRIVATE ITE_WITH_RENDER=1)
endif()
# the CLI lands at build/<preset>/ite
set_target_properties(ite PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
