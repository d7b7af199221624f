ite_add_test(NAME sim_test SOURCES ode_plant_test.cpp LIBS ite::hexapod PkgConfig::ODE LABELS unit)
if(NOT ITE_SANITIZE)
  ite_add_test(NAME step_allocation_test SOURCES step_allocation_test.cpp LIBS ite::hexapod
               LABELS unit)
endif()
if(ITE_WITH_RENDER)
  ite_add_test(NAME render_test SOURCES render_test.cpp LIBS ite::render ite::hexapod fmt::fmt
               LABELS unit)
endif()
if(ITE_WITH_MUJOCO)
  ite_add_test(NAME mujoco_plant_test SOURCES mujoco_plant_test.cpp
               LIBS ite::hexapod PkgConfig::ODE mujoco::mujoco Threads::Threads LABELS unit)
endif()
