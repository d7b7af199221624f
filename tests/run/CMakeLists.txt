# the run layer, driven on the arm and an analytic robot (no physics engine): builds in every
# preset
ite_add_test(NAME run_test SOURCES map_run_test.cpp adaptation_test.cpp run_stats_test.cpp
             LIBS ite::run ite::robots ite::arm Threads::Threads LABELS unit)
