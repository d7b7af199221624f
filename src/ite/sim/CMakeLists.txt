add_library(ite_sim robot_model.cpp plant.cpp settle.cpp ode/engine_guard.cpp ode/ode_plant.cpp)
add_library(ite::sim ALIAS ite_sim)
target_link_libraries(ite_sim PUBLIC ite::core Eigen3::Eigen PRIVATE ite_warnings PkgConfig::ODE fmt::fmt)
