# the run layer, driven on the arm (no physics engine): builds in every preset
ite_add_test(NAME run_test SOURCES map_run_test.cpp LIBS ite::run ite::robots ite::arm
             Threads::Threads LABELS unit)
