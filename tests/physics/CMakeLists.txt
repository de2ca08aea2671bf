add_library(colonsim_physics_testing STATIC tube_model.cc)
target_link_libraries(colonsim_physics_testing PUBLIC colonsim_physics)
colonsim_add_test(physics_test SOURCES world_test.cc wall_model_test.cc DEPS colonsim_physics_testing)
# wall_model_test checks the wall model, whose header is private to src/physics
target_include_directories(physics_test PRIVATE ${COLONSIM_ROOT}/src/physics)
# malloc, calloc and realloc are interposed in this binary only; the
# sanitizers own the allocator, so it is left out of their build
if(NOT COLONSIM_SANITIZE)
  colonsim_add_test(physics_alloc_test SOURCES alloc_test.cc DEPS colonsim_physics_testing)
endif()
# the recycling heap behind Bullet; its header is private to src/physics
colonsim_add_test(physics_pool_test SOURCES bullet_pool_test.cc DEPS colonsim_physics_testing
                  Threads::Threads)
target_include_directories(physics_pool_test PRIVATE ${COLONSIM_ROOT}/src/physics)
