add_library(ite_qd
  archive.cpp
  cma_es.cpp
  cma_mae_emitter.cpp
  cma_me_emitter.cpp
  cvt.cpp
  emitter.cpp
  emitter_config.cpp
  grid.cpp
  iso_line_emitter.cpp
  kd_tree.cpp
  map_elites.cpp
  mutation_emitter.cpp
  multi_emitter.cpp
  polynomial_emitter.cpp
  sampled_emitter.cpp
  selection.cpp
  state_text.cpp
  stats.cpp)
add_library(ite::qd ALIAS ite_qd)
target_link_libraries(ite_qd PUBLIC ite::core Threads::Threads PRIVATE ite_warnings fmt::fmt)
