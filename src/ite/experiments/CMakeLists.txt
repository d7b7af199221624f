# the paper's experiments (ite::experiments): plans, seeds, raw CSV, resume, summaries, claims.
# The arm's builds without a physics engine; the hexapod's needs ODE.
add_library(ite_experiments arm_experiment.cpp)
add_library(ite::experiments ALIAS ite_experiments)
target_link_libraries(ite_experiments PUBLIC ite::core ite::io ite::run ite::arm ite::robots
                      nlohmann_json::nlohmann_json PRIVATE ite_warnings fmt::fmt)
