ite_add_test(NAME qd_test
             SOURCES grid_test.cpp cvt_test.cpp
             LIBS ite::qd
             LABELS unit)
