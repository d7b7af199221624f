ite_add_test(NAME sim_test SOURCES ode_plant_test.cpp LIBS ite::hexapod PkgConfig::ODE LABELS unit)
