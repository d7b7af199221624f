# the planar arm: closed-form kinematics, no physics engine (builds in the core preset too)
add_library(ite_arm arm.cpp evaluator.cpp adaptation.cpp map_config.cpp robot.cpp)
add_library(ite::arm ALIAS ite_arm)
target_link_libraries(ite_arm PUBLIC ite::core ite::qd ite::adapt ite::io ite::run
                      PRIVATE ite_warnings fmt::fmt nlohmann_json::nlohmann_json)
