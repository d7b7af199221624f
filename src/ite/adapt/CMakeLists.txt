add_library(ite_adapt
  acquisition.cpp
  adapter.cpp
  bo_no_prior.cpp
  bo_params.cpp
  format.cpp
  mboa.cpp
  mboa_state.cpp
  policy_gradient.cpp
  posterior.cpp
  random_search.cpp
  repertoire.cpp
  robot_protocol.cpp)
add_library(ite::adapt ALIAS ite_adapt)
target_link_libraries(ite_adapt PUBLIC ite::core ite::qd ite::gp
                      PRIVATE ite_warnings nlohmann_json::nlohmann_json fmt::fmt)
