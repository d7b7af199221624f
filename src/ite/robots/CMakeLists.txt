add_library(ite_hexapod
  hexapod/controller.cpp
  hexapod/descriptor.cpp
  hexapod/damage.cpp
  hexapod/model.cpp
  hexapod/evaluator.cpp
  hexapod/params_io.cpp)
add_library(ite::hexapod ALIAS ite_hexapod)
target_link_libraries(ite_hexapod PUBLIC ite::core ite::qd ite::sim PRIVATE ite_warnings fmt::fmt)
if(ITE_WITH_MUJOCO)
  # users' own legged robots from MJCF (docs/mujoco.md, "Your own robot")
  add_library(ite_mjcf_robot mjcf/robot_config.cpp mjcf/evaluator.cpp)
  add_library(ite::mjcf_robot ALIAS ite_mjcf_robot)
  target_link_libraries(ite_mjcf_robot PUBLIC ite::core ite::qd ite::io ite::sim ite::hexapod
                        PRIVATE ite_warnings fmt::fmt)
endif()
