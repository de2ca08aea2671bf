colonsim_add_module(app SOURCES cmd_bench.cc cmd_colons.cc cmd_eval.cc cmd_render.cc cmd_seeds.cc cmd_supervise.cc cmd_teleop.cc cmd_train.cc evaluation.cc plots.cc teleop.cc video.cc
                    DEPS colonsim_rl colonsim_control colonsim_metrics colonsim_env colonsim_geometry CLI11::CLI11 ${OpenCV_LIBS})
add_executable(colonsim main.cc)
target_link_libraries(colonsim PRIVATE colonsim_app)
