colonsim_add_module(vision SOURCES lumen.cc overlay.cc
                    DEPS colonsim_common Eigen3::Eigen opencv_core opencv_imgproc)
