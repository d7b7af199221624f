add_library(ite_gp kernel.cpp cholesky.cpp gaussian_process.cpp format.cpp)
add_library(ite::gp ALIAS ite_gp)
target_link_libraries(ite_gp PUBLIC ite::core Eigen3::Eigen PRIVATE ite_warnings)
