ite_add_test(NAME io_test SOURCES map_io_test.cpp LIBS ite::io LABELS unit)
