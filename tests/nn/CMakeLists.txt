colonsim_add_test(nn_test
  SOURCES checkpoint_test.cc layers_test.cc net_test.cc optim_test.cc torch_reference_test.cc
  DEPS colonsim_nn)
target_compile_options(nn_test PRIVATE -Wno-maybe-uninitialized)
# layers_test checks the kernels, whose header is private to src/nn
target_include_directories(nn_test PRIVATE ${COLONSIM_ROOT}/src/nn)
# malloc, calloc and realloc are interposed in this binary only; the
# sanitizers own the allocator, so it is left out of their build
if(NOT COLONSIM_SANITIZE)
  colonsim_add_test(nn_alloc_test SOURCES alloc_test.cc DEPS colonsim_nn)
  target_compile_options(nn_alloc_test PRIVATE -Wno-maybe-uninitialized)
endif()
