colonsim_add_module(nn
  SOURCES checkpoint.cc kernels.cc layers.cc net.cc net_backward.cc net_config.cc optim.cc
  DEPS Eigen3::Eigen colonsim_common Threads::Threads)
target_link_libraries(colonsim_nn PRIVATE nlohmann_json::nlohmann_json)  # the bundle manifest
# the net splits its batch over a pool's threads (common/thread_pool.h);
# Eigen must not spawn any, and `omp simd` needs no OpenMP runtime
target_compile_definitions(colonsim_nn PRIVATE EIGEN_DONT_PARALLELIZE)
target_compile_options(colonsim_nn PRIVATE -fopenmp-simd)
target_compile_options(colonsim_nn PRIVATE -Wno-maybe-uninitialized)  # GCC 12 false alarms in Eigen AVX-512
