// Controllers drive the tip from what the camera gives: the frame and the
// lumen detected in it; nothing privileged (no pose, no centreline), except
// the oracle, which certifies that a colon can be traversed at all.
#ifndef COLONSIM_CONTROL_CONTROLLER_H_
#define COLONSIM_CONTROL_CONTROLLER_H_

#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "colonsim/common/config.h"
#include "colonsim/common/image.h"
#include "colonsim/env/colon_env.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::control {

class Controller {
 public:
  virtual ~Controller() = default;
  // a new episode (clears memory; reseeds any randomness)
  virtual void Reset(uint64_t seed) = 0;
  // the action for the current observation
  virtual env::Action Act(const Image& frame, const vision::Lumen& lumen) = 0;
  // the action for the env's current state: what the episode loop calls; a
  // camera-only controller acts on the observation and the detected lumen
  virtual env::Action ActOn(const env::ColonEnv& env) { return Act(env.observation(), env.info().lumen); }
  virtual std::string name() const = 0;
  // the square frame size it needs in px; 0 = any
  virtual int frame_size_px() const { return 0; }
};

//---------------------------------- rule-based ---------------------------------

struct RuleBasedConfig {
  double beta_per_px = 1.0 / 16;  // eq. (1) gain: action units per px of error at 128 px (ours)
  bool continuous = false;        // rotate by beta*error, or round it onto {-1,0,+1} (ours)
  bool operator==(const RuleBasedConfig&) const = default;
};
// reads a rule_based section (keys as in configs/env.yaml)
RuleBasedConfig RuleBasedFromConfig(const Config& section);

// the paper's baseline (Martin et al. 2020), eq. (1): dtheta = beta (P_L - P_c);
// with no lumen in view it has no signal and holds still, as in the paper
class RuleBasedController : public Controller {
 public:
  explicit RuleBasedController(const RuleBasedConfig& config) : config_(config) {}
  void Reset(uint64_t) override {}
  env::Action Act(const Image& frame, const vision::Lumen& lumen) override;
  std::string name() const override { return "rule-based"; }

 private:
  RuleBasedConfig config_;
};

//------------------------------------ random -----------------------------------

// uniform over the 27 discrete actions
class RandomController : public Controller {
 public:
  void Reset(uint64_t seed) override { rng_.seed(seed); }
  env::Action Act(const Image& frame, const vision::Lumen& lumen) override;
  std::string name() const override { return "random"; }

 private:
  std::mt19937_64 rng_;
};

//------------------------------------ oracle -----------------------------------

struct OracleConfig {
  double lookahead_mm = 20;  // turns the capsule's axis towards the centreline this far ahead of its centre (ours)
  double deadband_deg = 3;   // leaves smaller angles alone (ours)
  double insert_cone_deg = 90;  // inserts while the centreline ahead is this close to the view axis; 90: whenever it lies in front, so the wall guides the capsule round a bend instead of the capsule turning on the spot (ours)
  bool detector_insertion = false;  // inserts by the paper's rule on the detector's lumen, as a policy must: its steering alone is privileged (ours)
  double centre_lumen_deg = 0;  // centres the detected lumen as the rule-based does while its centre lies this close to the centreline ahead, seen from the camera; 0: never (ours)
  bool operator==(const OracleConfig&) const = default;
};
// reads an oracle section (keys as in configs/env.yaml)
OracleConfig OracleFromConfig(const Config& section);

// one discrete step per axis turning the view towards `target_mm` (the
// oracle and the simulated user steer at the centreline ahead)
env::Action SteerAt(const geometry::Pose& tip, const Eigen::Vector3d& target_mm, double deadband_deg);
// the simulated user's target: the centreline `lookahead_mm` past the tip's arc
env::Action SteerAtCenterline(const env::ColonEnv& env, double lookahead_mm, double deadband_deg);

// privileged: steers at the centreline ahead of the capsule's centre and inserts under the paper's
// rule, insert while the lumen is seen, with the true lumen (the centreline
// ahead near the view axis) instead of the detector's; independent of
// perception, so its success certifies that the world lets a colon be traversed.
// With centre_lumen_deg it centres the detected lumen where that lumen is the
// way on, as the paper's centring reward asks, and steers by the centreline
// where the view does not show the way (a teacher whose choices the frame
// explains)
class OracleController : public Controller {
 public:
  explicit OracleController(const OracleConfig& config) : config_(config) {}
  void Reset(uint64_t) override { segment_ = -1; }
  // it needs the env: with a frame alone it holds still
  env::Action Act(const Image&, const vision::Lumen&) override { return {}; }
  env::Action ActOn(const env::ColonEnv& env) override;
  std::string name() const override { return config_.detector_insertion ? "oracle-steering" : "oracle"; }

 private:
  OracleConfig config_;
  RuleBasedController centring_{RuleBasedConfig{}};
  // where along the centreline it is, tracked step by step in a small
  // window: a CT centreline kinks in a wide lumen, so the nearest point of
  // the whole line can jump by centimetres while the tip moves a millimetre
  int segment_ = -1;
};

//------------------------------------ policy -----------------------------------

struct PolicyConfig {
  bool deterministic = false;  // act by each branch's most likely action instead of sampling it (ours; ML-Agents samples at inference by default)
  bool operator==(const PolicyConfig&) const = default;
};
// reads a policy section (keys as in configs/env.yaml)
PolicyConfig PolicyFromConfig(const Config& section);

// what the learner provides: a trained policy acting on frames alone
class Policy {
 public:
  virtual ~Policy() = default;
  // clears the recurrent state for a new episode; seeds any sampling
  virtual void Reset(uint64_t seed) = 0;
  // the action for one frame; deterministic = the most likely action per branch
  virtual env::Action Act(const Image& frame, bool deterministic) = 0;
  // the square frame size it needs in px; 0 = any
  virtual int frame_size_px() const { return 0; }
};

// a Policy as a Controller: eval's policy:PATH
class PolicyController : public Controller {
 public:
  PolicyController(std::unique_ptr<Policy> policy, std::string name, bool deterministic)
      : policy_(std::move(policy)), name_(std::move(name)), deterministic_(deterministic) {}
  void Reset(uint64_t seed) override { policy_->Reset(seed); }
  env::Action Act(const Image& frame, const vision::Lumen&) override {
    return policy_->Act(frame, deterministic_);
  }
  std::string name() const override { return name_; }
  int frame_size_px() const override { return policy_->frame_size_px(); }

 private:
  std::unique_ptr<Policy> policy_;
  std::string name_;
  bool deterministic_;
};

}  // namespace colonsim::control

#endif  // COLONSIM_CONTROL_CONTROLLER_H_
