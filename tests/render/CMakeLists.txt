colonsim_add_test(render_test SOURCES render_test.cc DEPS colonsim_render)
# not a test: writes PNGs of the inline tube for looking at the camera model
add_executable(render_preview render_preview.cc)
target_link_libraries(render_preview PRIVATE colonsim_render opencv_imgcodecs opencv_imgproc)
# not a test: renders a real colon down its centreline, writes PNGs, prints ms per frame
add_executable(render_colon render_colon.cc)
target_link_libraries(render_colon PRIVATE colonsim_render colonsim_geometry opencv_imgcodecs opencv_imgproc)
