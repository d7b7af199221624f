# mujoco/mjcf.cpp writes MJCF text (no MuJoCo needed): built always, so that every build of the
# CLI links (ite model export refuses --physics mujoco without the backend)
add_library(ite_sim robot_model.cpp plant.cpp settle.cpp physics.cpp ode/engine_guard.cpp
            ode/ode_plant.cpp mujoco/mjcf.cpp)
add_library(ite::sim ALIAS ite_sim)
target_link_libraries(ite_sim PUBLIC ite::core Eigen3::Eigen PRIVATE ite_warnings PkgConfig::ODE fmt::fmt)
if(ITE_WITH_RENDER)
  add_subdirectory(render)
endif()
if(ITE_WITH_MUJOCO)
  # MuJoCo stays inside sim/: its headers are private to this target
  target_sources(ite_sim PRIVATE mujoco/mujoco_plant.cpp mujoco/bare_loop.cpp
              mujoco/mjcf_simulation.cpp)
  target_link_libraries(ite_sim PRIVATE mujoco::mujoco)
  target_compile_definitions(ite_sim PUBLIC ITE_WITH_MUJOCO=1)
endif()
