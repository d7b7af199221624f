add_library(ite_gp kernel.cpp cholesky.cpp gaussian_process.cpp)
add_library(ite::gp ALIAS ite_gp)
target_link_libraries(ite_gp PUBLIC ite::core Eigen3::Eigen PRIVATE ite_warnings)

# the AVX2 cross-covariance: its own translation unit built with -mavx2 (no -mfma, so results are
# bit-identical to the SSE2 code), used only when the processor reports AVX2 at run time
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$"
   AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(ite_gp PRIVATE kernel_avx2.cpp)
  set_source_files_properties(kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  target_compile_definitions(ite_gp PRIVATE ITE_GP_HAVE_AVX2=1)
endif()
