add_library(ite_core atomic_file.cpp error.cpp file_lock.cpp genome_text.cpp number.cpp statistics.cpp
            version.cpp)
add_library(ite::core ALIAS ite_core)
target_include_directories(ite_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(ite_core PRIVATE ITE_GIT_REVISION="${ITE_GIT_REVISION}"
                           ITE_VERSION="${PROJECT_VERSION}")
target_link_libraries(ite_core PUBLIC Eigen3::Eigen PRIVATE ite_warnings)
