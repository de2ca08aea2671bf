colonsim_add_test(vision_test SOURCES vision_test.cc DEPS colonsim_vision colonsim_render colonsim_geometry)
# not a test: detection on rendered views of a colon, with timings
add_executable(lumen_bench lumen_bench.cc)
target_link_libraries(lumen_bench PRIVATE colonsim_vision colonsim_render colonsim_geometry
                      opencv_imgcodecs opencv_imgproc)
