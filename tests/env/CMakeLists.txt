colonsim_add_test(env_test SOURCES colon_env_test.cc vec_env_test.cc DEPS colonsim_env)
