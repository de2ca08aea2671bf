colonsim_add_module(metrics SOURCES metrics.cc report.cc table.cc trajectory.cc
                    DEPS colonsim_common Eigen3::Eigen nlohmann_json::nlohmann_json)
