# the run layer: a robot seam (run::Robot) and the runs that drive it without knowing which robot
# it is (MapRun, run_adaptation). Depends on core, qd, adapt and io only: no robot, no physics
# engine.
find_package(tomlplusplus REQUIRED)
add_library(ite_run map_run.cpp adaptation.cpp run_stats.cpp)
add_library(ite::run ALIAS ite_run)
target_link_libraries(ite_run PUBLIC ite::core ite::qd ite::adapt ite::io
                      PRIVATE ite_warnings fmt::fmt tomlplusplus::tomlplusplus)
