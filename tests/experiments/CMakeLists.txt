# the paper's experiments in the library: plans, raw.csv, summaries and the arm's experiment
# need no physics engine
ite_add_test(NAME experiments_test
             SOURCES arm_experiment_test.cpp hexapod_plan_test.cpp hexapod_summary_test.cpp
             LIBS ite::experiments fmt::fmt LABELS unit)
