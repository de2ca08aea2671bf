colonsim_add_test(common_test SOURCES config_test.cc csv_test.cc fs_test.cc progress_test.cc sampling_test.cc
                  thread_pool_test.cc
                  DEPS colonsim_common)
