find_package(OpenMP REQUIRED COMPONENTS CXX)
colonsim_add_module(nn
  SOURCES checkpoint.cc kernels.cc layers.cc net.cc net_config.cc optim.cc
  DEPS Eigen3::Eigen colonsim_common)
target_link_libraries(colonsim_nn PRIVATE OpenMP::OpenMP_CXX)
# the net splits its batch over threads itself; Eigen must not spawn its own
target_compile_definitions(colonsim_nn PRIVATE EIGEN_DONT_PARALLELIZE)
target_compile_options(colonsim_nn PRIVATE -Wno-maybe-uninitialized)  # GCC 12 false alarms in Eigen AVX-512
