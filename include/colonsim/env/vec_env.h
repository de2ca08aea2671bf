// N ColonEnvs stepped together on the T threads of a pool, env i on pool
// thread i % T for its whole life (and so its OSMesa context); between calls
// the pool is free for other work (the learner's net). Finished envs reset
// themselves with their next episode seed, so a batch always holds N
// live episodes; what ended is reported in the step's terminated / truncated
// flags (as Gymnasium and envpool separate them) and ends. An ended
// episode's last observation is kept (a learner bootstraps from a truncated
// one's value; Gymnasium's vector envs report it as final_observation).
#ifndef COLONSIM_ENV_VEC_ENV_H_
#define COLONSIM_ENV_VEC_ENV_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "colonsim/common/thread_pool.h"
#include "colonsim/env/colon_env.h"

namespace colonsim::env {

// the seed of episode `episode` of env `env` in a run seeded `run_seed`
uint64_t EpisodeSeed(uint64_t run_seed, int env, int64_t episode);

class VecEnv {
 public:
  // episode k of env i runs models[(i + k * num_envs + run_seed) % M]: with
  // more colons than envs (a generated distribution) every colon takes its
  // turn; an env is rebuilt, on its own thread, when its colon changes.
  // `pool` steps the envs and must outlive this.
  VecEnv(std::vector<std::shared_ptr<const geometry::ColonModel>> models, const EnvConfig& config,
         int num_envs, ThreadPool& pool, uint64_t run_seed);
  ~VecEnv();
  VecEnv(const VecEnv&) = delete;
  VecEnv& operator=(const VecEnv&) = delete;

  // ---------------------------------- stepping -------------------------------
  // starts episode 0 of every env
  void Reset();
  // the same under another run seed: episode k of env i is then what a
  // VecEnv built with `run_seed` runs
  void Reset(uint64_t run_seed);
  // one step of every env; an env that ends is reset (auto-reset) and its
  // observation is the new episode's first; its final info is in last_info
  // and its final observation in final_observation
  void Step(const std::vector<Action>& actions);

  // ---------------------------------- results --------------------------------
  int num_envs() const { return static_cast<int>(envs_.size()); }
  int frame_bytes() const { return frame_bytes_; }
  // N frames, H x W x 3 each, contiguous
  const std::vector<uint8_t>& observations() const { return observations_; }
  const std::vector<double>& rewards() const { return rewards_; }
  // per env, about the last step: the episode reached a terminal state
  // (caecum, back at the start, failure); the time limit cut it
  // (EndReason::kHorizon), so the state it stopped in still has a future;
  // either of the two
  const std::vector<uint8_t>& terminated() const { return terminated_; }
  const std::vector<uint8_t>& truncated() const { return truncated_; }
  const std::vector<uint8_t>& dones() const { return dones_; }
  const std::vector<EndReason>& ends() const { return ends_; }
  // env i's last observation (H x W x 3) of the episode the last step
  // ended; valid only where dones()[i]
  const uint8_t* final_observation(int i) const {
    return &final_observations_[static_cast<size_t>(i) * frame_bytes_];
  }
  // the current info of env i, and its info at the end of its last episode
  const EnvInfo& info(int i) const { return envs_[i]->info(); }
  const EnvInfo& last_info(int i) const { return last_info_[i]; }
  const geometry::ColonModel& model(int i) const { return envs_[i]->model(); }
  // env i itself, read-only, between steps (a privileged teacher reads its state)
  const ColonEnv& env(int i) const { return *envs_[i]; }
  int64_t episodes_started(int i) const { return episode_[i]; }

 private:
  // runs f(i) for every env on the env's own thread and waits; rethrows the
  // first error
  void RunOnEnvThreads(const std::function<void(int)>& f);
  // every env destroyed on its own thread
  void DestroyEnvs();
  void CopyObservation(int i);
  // env i ready for its episode k (rebuilt if that episode's colon differs), reset
  void StartEpisode(int i, int64_t k);

  std::vector<std::shared_ptr<const geometry::ColonModel>> models_;
  EnvConfig config_;
  ThreadPool* pool_;
  std::vector<std::unique_ptr<ColonEnv>> envs_;  // env i on pool thread i % pool size
  std::vector<uint8_t> observations_;
  std::vector<double> rewards_;
  std::vector<uint8_t> terminated_, truncated_, dones_;
  std::vector<EndReason> ends_;
  std::vector<uint8_t> final_observations_;  // [N, frame], written only when an episode ends
  std::vector<EnvInfo> last_info_;
  std::vector<int64_t> episode_;
  uint64_t run_seed_;
  int frame_bytes_ = 0;
};

}  // namespace colonsim::env

#endif  // COLONSIM_ENV_VEC_ENV_H_
