colonsim_add_test(app_test SOURCES evaluation_test.cc DEPS colonsim_app)
