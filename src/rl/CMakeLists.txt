colonsim_add_module(rl SOURCES learner.cc ppo_config.cc ppo_loss.cc rollout.cc run_store.cc train_progress.cc trainer.cc
                    DEPS colonsim_control colonsim_env colonsim_nn colonsim_geometry nlohmann_json::nlohmann_json)
