ite_add_test(NAME core_test SOURCES parallel_test.cpp rng_test.cpp statistics_test.cpp
             file_safety_test.cpp number_test.cpp genome_text_test.cpp LIBS ite::core Threads::Threads
             LABELS unit)
