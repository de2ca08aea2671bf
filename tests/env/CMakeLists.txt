colonsim_add_test(env_test SOURCES colon_env_test.cc vec_env_test.cc DEPS colonsim_env)
colonsim_add_test(env_alloc_test SOURCES alloc_test.cc DEPS colonsim_env colonsim_render)
