colonsim_add_module(common SOURCES config.cc DEPS yaml-cpp Eigen3::Eigen)
