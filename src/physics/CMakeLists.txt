colonsim_add_module(physics SOURCES world.cc patch.cc contact.cc wall_model.cc world_config.cc
                    bullet_pool.cc
                    DEPS colonsim_geometry colonsim_common ${BULLET_LIBRARIES})
# Bullet stays private to physics
target_include_directories(colonsim_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
