colonsim_add_test(rl_test SOURCES learner_test.cc ppo_loss_test.cc rollout_test.cc trainer_test.cc DEPS colonsim_rl)
# the resume test runs the real binary in child processes
add_dependencies(rl_test colonsim)
target_compile_definitions(rl_test PRIVATE COLONSIM_BIN="$<TARGET_FILE:colonsim>")
