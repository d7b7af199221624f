ite_add_test(NAME adapt_test
             SOURCES repertoire_test.cpp posterior_test.cpp mboa_test.cpp mboa_state_test.cpp
                     baselines_test.cpp robot_protocol_test.cpp
             LIBS ite::adapt
             LABELS unit)
ite_add_test(NAME adapt_integration_test
             SOURCES adapt_integration_test.cpp
             LIBS ite::adapt
             LABELS integration)
