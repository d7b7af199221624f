find_package(ZLIB REQUIRED)
ite_add_test(NAME io_test SOURCES map_io_test.cpp map_invariants_test.cpp toml_config_test.cpp
             csv_test.cpp
             LIBS ite::io ZLIB::ZLIB
             LABELS unit)
