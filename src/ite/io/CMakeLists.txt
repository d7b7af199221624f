find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)
add_library(ite_io csv.cpp map_io.cpp map_text.cpp toml_config.cpp)
add_library(ite::io ALIAS ite_io)
target_link_libraries(ite_io PUBLIC ite::core ite::qd PRIVATE ite_warnings tomlplusplus::tomlplusplus
                      ZLIB::ZLIB fmt::fmt)
