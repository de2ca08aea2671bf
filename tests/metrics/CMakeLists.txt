colonsim_add_test(metrics_test
  SOURCES metrics_test.cc report_test.cc table_test.cc trajectory_test.cc
  DEPS colonsim_metrics)
