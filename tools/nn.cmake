# bench_nn: samples/s of the learner's network (tools/bench_nn.sh compares it with PyTorch)
add_executable(bench_nn ${COLONSIM_ROOT}/tools/bench/bench_nn.cc)
target_link_libraries(bench_nn PRIVATE colonsim_nn)
target_compile_options(bench_nn PRIVATE -Wno-maybe-uninitialized)
