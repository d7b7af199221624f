add_library(ite_hexapod
  hexapod/controller.cpp
  hexapod/descriptor.cpp
  hexapod/damage.cpp
  hexapod/model.cpp
  hexapod/evaluator.cpp
  hexapod/params_io.cpp)
add_library(ite::hexapod ALIAS ite_hexapod)
target_link_libraries(ite_hexapod PUBLIC ite::core ite::qd ite::sim PRIVATE ite_warnings fmt::fmt)
