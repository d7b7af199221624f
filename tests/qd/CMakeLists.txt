ite_add_test(NAME qd_test
             SOURCES archive_test.cpp cma_es_test.cpp cma_me_test.cpp cvt_test.cpp emitter_test.cpp
                     emitter_config_test.cpp grid_test.cpp map_elites_test.cpp
                     multi_emitter_test.cpp selection_test.cpp
             LIBS ite::qd
             LABELS unit)
ite_add_test(NAME qd_integration_test
             SOURCES map_elites_integration_test.cpp
             LIBS ite::qd Threads::Threads
             LABELS integration)
