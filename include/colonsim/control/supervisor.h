// The paper's supervision protocol ("Supervision", control strategies 2 and
// 3): the autonomous controller asks for help when it has not seen the lumen
// for `search_steps` (rule-based: at once; DVC: after 50 steps), and the user
// may override it on unsafe motion (pressing the wall, going back). While in
// control the user steers; it hands back once the lumen is centred again.
// The user is either simulated (below: privileged state, a reaction delay
// and a skill) or a person at the keyboard (app/teleop).
#ifndef COLONSIM_CONTROL_SUPERVISOR_H_
#define COLONSIM_CONTROL_SUPERVISOR_H_

#include <random>

#include "colonsim/common/config.h"
#include "colonsim/env/colon_env.h"

namespace colonsim::control {

struct SupervisionConfig {
  int search_steps = 50;           // lumen lost this long: DVC asks for the user (paper: 50)
  int search_steps_rule_based = 0; // the rule-based controller asks at once (paper)
  double unsafe_wall_mm = 15;      // wall pushed this far: the user overrides (ours; half a perforation)
  double reversal_mm = 15;         // tip this far behind its furthest arc: overrides (ours)
  double handback_ld = 0.25;       // lumen this centred (LD) before the user hands back (ours)
  double lookahead_mm = 30;        // the user steers at the centreline this far ahead (ours)
  double deadband_deg = 3;         // the user leaves smaller errors alone (ours)
  double reaction_delay_s = 0.3;   // the user acts this long after a demand or an unsafe motion (ours)
  double skill = 1.0;              // share of steps the user's command is right, else random (ours)
  bool operator==(const SupervisionConfig&) const = default;
};
// reads a supervision section (keys as in configs/env.yaml)
SupervisionConfig SupervisionFromConfig(const Config& section);

// ---------------------------------------------------------------- the user

// whoever supervises: asked every step, in the protocol's order
class User {
 public:
  virtual ~User() = default;
  // a new episode
  virtual void Reset(uint64_t seed) { (void)seed; }
  // while the controller drives: take control now (an override)?
  virtual bool Overrides(const env::ColonEnv& env) = 0;
  // control has just passed to the user (by override or by demand)
  virtual void TakeOver() {}
  // while the user drives: the command
  virtual env::Action Steer(const env::ColonEnv& env) = 0;
  // while the user drives: give control back now?
  virtual bool HandsBack(const env::ColonEnv& env) = 0;
};

// a simulated user for headless studies: it sees the pose and the
// centreline, as a person sees the whole screen and knows the anatomy
class SimulatedUser : public User {
 public:
  SimulatedUser(const SupervisionConfig& config, double dt_s);
  void Reset(uint64_t seed) override;
  // unsafe for longer than the reaction delay: wall pressed or tip gone back
  bool Overrides(const env::ColonEnv& env) override;
  // its reaction starts over: after a hand-back it notices unsafe motion as
  // late as ever
  void TakeOver() override { steps_in_control_ = 0, unsafe_steps_ = 0; }
  // idle for the reaction delay, then one discrete step per axis towards the
  // centreline ahead, inserting by hand; with probability 1 - skill a random
  // command instead
  env::Action Steer(const env::ColonEnv& env) override;
  // the lumen seen near the centre, the wall let go, the tip on its way in
  bool HandsBack(const env::ColonEnv& env) override;

 private:
  SupervisionConfig config_;
  int delay_steps_;
  int unsafe_steps_ = 0;
  int steps_in_control_ = 0;
  std::mt19937_64 rng_;
};

// -------------------------------------------------------------- the protocol

class Supervisor {
 public:
  enum class Mode { kAutonomous = 0, kOverride = 1, kDemanded = 2 };

  // search_steps: the controller's patience without a lumen (see the config);
  // `user` must outlive the supervisor
  Supervisor(User* user, int search_steps) : user_(user), search_steps_(search_steps) {}

  // a new episode: autonomous, counters zero
  void Reset(uint64_t seed);
  // the action to apply after the controller proposed `autonomous` for the
  // env's current state; switches between the controller and the user
  env::Action Filter(const env::ColonEnv& env, const env::Action& autonomous);

  Mode mode() const { return mode_; }
  int overrides() const { return overrides_; }
  int demands() const { return demands_; }

 private:
  User* user_;
  int search_steps_;
  Mode mode_ = Mode::kAutonomous;
  int lost_steps_ = 0;
  int overrides_ = 0;
  int demands_ = 0;
};

// the search patience of a controller spec ("rule-based": at once)
int SearchSteps(const SupervisionConfig& config, const std::string& controller);

}  // namespace colonsim::control

#endif  // COLONSIM_CONTROL_SUPERVISOR_H_
