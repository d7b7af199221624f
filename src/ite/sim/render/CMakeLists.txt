# Offscreen rendering of robots (MuJoCo's renderer on an OSMesa software context: no display,
# no GPU). It draws the bodies of any sim::RobotModel in given poses, whatever physics moved them.
find_package(mujoco REQUIRED CONFIG)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(ite_render scene_renderer.cpp)
add_library(ite::render ALIAS ite_render)
target_link_libraries(ite_render PUBLIC ite::sim Eigen3::Eigen
                      PRIVATE ite_warnings mujoco::mujoco PkgConfig::OSMESA fmt::fmt)
