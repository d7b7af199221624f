# Google Benchmark programs (not part of ctest). Run e.g. build/release/bench/hexapod_bench.
function(ite_add_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark ite_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

if(ITE_WITH_ODE)
  ite_add_bench(hexapod_bench ite::hexapod)
endif()
if(ITE_WITH_MUJOCO)
  ite_add_bench(mujoco_bench ite::hexapod)
endif()
# module benchmarks declare themselves in bench/<module>.cmake
foreach(module qd gp adapt)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}.cmake AND NOT ${module} IN_LIST ITE_EXCLUDE)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}.cmake)
  endif()
endforeach()
