colonsim_add_module(control SOURCES controller.cc network_policy.cc policy_runner.cc supervisor.cc DEPS colonsim_env colonsim_nn)
