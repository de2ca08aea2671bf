#include "colonsim/control/supervisor.h"

#include "colonsim/control/controller.h"

#include <algorithm>
#include <cmath>

namespace colonsim::control {

SupervisionConfig SupervisionFromConfig(const Config& cfg) {
  SupervisionConfig c;
  c.search_steps = cfg.GetInt("search_steps", c.search_steps, 0, 100000);
  c.search_steps_rule_based = cfg.GetInt("search_steps_rule_based", c.search_steps_rule_based, 0, 100000);
  c.unsafe_wall_mm = cfg.GetDouble("unsafe_wall_mm", c.unsafe_wall_mm, 0.1, 1000);
  c.reversal_mm = cfg.GetDouble("reversal_mm", c.reversal_mm, 0.1, 10000);
  c.handback_ld = cfg.GetDouble("handback_ld", c.handback_ld, 0, 1);
  c.lookahead_mm = cfg.GetDouble("lookahead_mm", c.lookahead_mm, 1, 500);
  c.deadband_deg = cfg.GetDouble("deadband_deg", c.deadband_deg, 0, 45);
  c.reaction_delay_s = cfg.GetDouble("reaction_delay_s", c.reaction_delay_s, 0, 60);
  c.skill = cfg.GetDouble("skill", c.skill, 0, 1);
  return c;
}

int SearchSteps(const SupervisionConfig& config, const std::string& controller) {
  return controller == "rule-based" ? config.search_steps_rule_based : config.search_steps;
}

// ------------------------------------------------------------ simulated user

namespace {

// how far the tip is behind the furthest point it reached
double BehindMm(const env::ColonEnv& env) {
  return env.info().max_progress * env.model().centerline.length_mm() - env.info().arc_mm;
}

}  // namespace

SimulatedUser::SimulatedUser(const SupervisionConfig& config, double dt_s)
    : config_(config), delay_steps_(static_cast<int>(std::lround(config.reaction_delay_s / dt_s))) {}

void SimulatedUser::Reset(uint64_t seed) {
  unsafe_steps_ = 0;
  steps_in_control_ = 0;
  rng_.seed(seed ^ 0x9e3779b97f4a7c15ULL);  // apart from the env's own stream
}

bool SimulatedUser::Overrides(const env::ColonEnv& env) {
  const bool unsafe =
      env.info().wall.max_displacement_mm > config_.unsafe_wall_mm || BehindMm(env) > config_.reversal_mm;
  unsafe_steps_ = unsafe ? unsafe_steps_ + 1 : 0;
  // a person notices after the reaction delay, and only if it lasts
  return unsafe_steps_ > delay_steps_;
}

env::Action SimulatedUser::Steer(const env::ColonEnv& env) {
  env::Action a;
  a.insertion = env::Action::Insertion::kHold;
  if (steps_in_control_++ < delay_steps_) return a;  // still reaching for the joystick
  a.insertion = env::Action::Insertion::kPush;
  if (config_.skill < 1 && std::uniform_real_distribution<double>(0, 1)(rng_) >= config_.skill) {
    std::uniform_int_distribution<int> step(-1, 1);
    a.pitch = step(rng_), a.yaw = step(rng_), a.roll = step(rng_);
    return a;
  }
  // turn the view towards the centreline a little ahead, one discrete step
  // per axis, as with a joystick
  const env::Action steer = SteerAtCenterline(env, config_.lookahead_mm, config_.deadband_deg);
  a.yaw = steer.yaw;
  a.pitch = steer.pitch;
  return a;
}

bool SimulatedUser::HandsBack(const env::ColonEnv& env) {
  const env::EnvInfo& info = env.info();
  const bool facing_back = info.tip.Forward().dot(env.model().centerline.TangentAt(info.arc_mm)) < 0;
  return info.lumen.detected && info.lumen.ld <= config_.handback_ld &&
         info.wall.max_displacement_mm <= 0.5 * config_.unsafe_wall_mm && !facing_back &&
         BehindMm(env) <= 0.5 * config_.reversal_mm;
}

// --------------------------------------------------------------- protocol

void Supervisor::Reset(uint64_t seed) {
  mode_ = Mode::kAutonomous;
  lost_steps_ = 0;
  overrides_ = 0;
  demands_ = 0;
  user_->Reset(seed);
}

env::Action Supervisor::Filter(const env::ColonEnv& env, const env::Action& autonomous) {
  lost_steps_ = env.info().lumen.detected ? 0 : lost_steps_ + 1;
  if (mode_ == Mode::kAutonomous) {
    if (user_->Overrides(env)) {
      mode_ = Mode::kOverride;
      ++overrides_;
      user_->TakeOver();
    } else if (lost_steps_ > search_steps_) {
      mode_ = Mode::kDemanded;
      ++demands_;
      user_->TakeOver();
    }
  } else if (user_->HandsBack(env)) {
    mode_ = Mode::kAutonomous;
  }
  return mode_ == Mode::kAutonomous ? autonomous : user_->Steer(env);
}

}  // namespace colonsim::control
