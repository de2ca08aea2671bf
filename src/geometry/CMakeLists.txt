colonsim_add_module(geometry SOURCES colon.cc generator.cc io.cc stats.cc
                    DEPS colonsim_common Eigen3::Eigen)
target_link_libraries(colonsim_geometry PRIVATE assimp::assimp)
