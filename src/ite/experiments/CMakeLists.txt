# the paper's experiments (ite::experiments): plans, seeds, raw CSV, resume, summaries, claims.
# The arm's and the hexapod's plans and summaries build without a physics engine.
add_library(ite_experiments arm_experiment.cpp hexapod_plan.cpp hexapod_results.cpp
            hexapod_summary.cpp)
add_library(ite::experiments ALIAS ite_experiments)
target_link_libraries(ite_experiments PUBLIC ite::core ite::io ite::run ite::arm ite::robots
                      nlohmann_json::nlohmann_json PRIVATE ite_warnings fmt::fmt)
if(ITE_WITH_ODE)
  # the hexapod's experiment driver: the damaged hexapod of the registry, the 2015 noise
  target_sources(ite_experiments PRIVATE hexapod_experiment.cpp)
  target_link_libraries(ite_experiments PRIVATE ite::hexapod)
endif()
