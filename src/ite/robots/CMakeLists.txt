find_package(tomlplusplus REQUIRED)
add_library(ite_hexapod
  hexapod/controller.cpp
  hexapod/descriptor.cpp
  hexapod/descriptor_evaluator.cpp
  hexapod/damage.cpp
  hexapod/map_config.cpp
  hexapod/model.cpp
  hexapod/evaluator.cpp
  hexapod/noise.cpp
  hexapod/params_io.cpp
  hexapod/robot.cpp)
add_library(ite::hexapod ALIAS ite_hexapod)
# robot.cpp: the hexapod behind run::Robot (run/robot.hpp: maps from io, adapters from adapt)
target_link_libraries(ite_hexapod PUBLIC ite::core ite::qd ite::io ite::adapt ite::run ite::sim
                      PRIVATE ite_warnings fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
if(ITE_WITH_MUJOCO)
  # users' own legged robots from MJCF (docs/mujoco.md, "Your own robot")
  add_library(ite_mjcf_robot mjcf/robot_config.cpp mjcf/model.cpp mjcf/evaluator.cpp
              mjcf/robot.cpp)
  add_library(ite::mjcf_robot ALIAS ite_mjcf_robot)
  target_link_libraries(ite_mjcf_robot PUBLIC ite::core ite::qd ite::io ite::adapt ite::run
                        ite::sim ite::hexapod PRIVATE ite_warnings fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
endif()
if(ITE_WITH_RENDER)
  # `ite render` draws the hexapod and MJCF robots (Robot::render_trial)
  target_link_libraries(ite_hexapod PRIVATE ite::render)
  target_compile_definitions(ite_hexapod PRIVATE ITE_WITH_RENDER=1)
  target_link_libraries(ite_mjcf_robot PRIVATE ite::render)
  target_compile_definitions(ite_mjcf_robot PRIVATE ITE_WITH_RENDER=1)
endif()
