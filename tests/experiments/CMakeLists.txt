# the paper's experiments in the library; the arm's need no physics engine
ite_add_test(NAME experiments_test SOURCES arm_experiment_test.cpp
             LIBS ite::experiments fmt::fmt LABELS unit)
