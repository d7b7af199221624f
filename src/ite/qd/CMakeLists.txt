add_library(ite_qd INTERFACE)
add_library(ite::qd ALIAS ite_qd)
target_link_libraries(ite_qd INTERFACE ite::core)
