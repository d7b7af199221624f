ite_add_test(NAME hexapod_unit_test
  SOURCES hexapod/controller_test.cpp hexapod/model_test.cpp hexapod/damage_test.cpp
          hexapod/params_io_test.cpp hexapod/map_config_test.cpp
  LIBS ite::hexapod LABELS unit)
ite_add_test(NAME hexapod_sim_test
  SOURCES hexapod/evaluator_test.cpp hexapod/calibration_test.cpp hexapod/descriptor_test.cpp
  LIBS ite::hexapod Threads::Threads LABELS integration)
ite_add_test(NAME hexapod_robot_test SOURCES hexapod/robot_test.cpp
             LIBS ite::hexapod ite::robots Threads::Threads LABELS integration)
if(ITE_WITH_MUJOCO)
  ite_add_test(NAME mujoco_convergence_test SOURCES hexapod/mujoco_convergence_test.cpp
               LIBS ite::hexapod Threads::Threads LABELS slow)
endif()
if(ITE_WITH_MUJOCO)
  ite_add_test(NAME mjcf_robot_test SOURCES mjcf/mjcf_robot_test.cpp mjcf/robot_test.cpp
               LIBS ite::mjcf_robot ite::robots Threads::Threads LABELS integration)
endif()
