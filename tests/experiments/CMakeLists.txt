# the paper's experiments in the library: plans, raw.csv, summaries and the arm's experiment
# need no physics engine
ite_add_test(NAME experiments_test
             SOURCES arm_experiment_test.cpp hexapod_plan_test.cpp hexapod_summary_test.cpp
             LIBS ite::experiments fmt::fmt LABELS unit)
if(ITE_WITH_ODE)
  # the hexapod experiments (ODE): resume, refusals, and the descriptor maps against `ite map`
  ite_add_test(NAME hexapod_experiment_test SOURCES hexapod_experiment_test.cpp
               LIBS ite::experiments ite::hexapod fmt::fmt LABELS unit)
  add_dependencies(hexapod_experiment_test ite)
endif()
