add_subdirectory(core)
add_subdirectory(qd)
add_subdirectory(io)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gp/CMakeLists.txt AND NOT "gp" IN_LIST ITE_EXCLUDE)
  add_subdirectory(gp)
endif()
add_subdirectory(adapt)
add_subdirectory(run)  # knows no robot and no engine
add_subdirectory(robots/arm)  # no physics engine
if(ITE_WITH_ODE)
  add_subdirectory(sim)
  add_subdirectory(robots)
endif()
# the robot registry (robots::make_robot): links every robot library this build has
add_library(ite_robots robots/registry.cpp)
add_library(ite::robots ALIAS ite_robots)
target_link_libraries(ite_robots PUBLIC ite::run PRIVATE ite::arm
                      $<$<BOOL:${ITE_WITH_ODE}>:ite::hexapod>
                      $<$<BOOL:${ITE_WITH_MUJOCO}>:ite::mjcf_robot> ite_warnings fmt::fmt)
target_compile_definitions(ite_robots PRIVATE $<$<BOOL:${ITE_WITH_ODE}>:ITE_WITH_ODE=1>
                           $<$<BOOL:${ITE_WITH_MUJOCO}>:ITE_WITH_MUJOCO=1>)
add_subdirectory(experiments)  # the paper's experiments, on the robots of the registry
