ite_add_test(NAME gp_test
             SOURCES kernel_test.cpp cholesky_test.cpp gaussian_process_test.cpp
             LIBS ite::gp
             LABELS unit)
