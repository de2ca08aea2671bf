// The paper's supervision protocol ("Supervision", control strategies 2 and
// 3) with a simulated user: the autonomous controller asks for help when it
// has not seen the lumen for `search_steps` (rule-based: at once; DVC: after
// 50 steps), and the user overrides it on unsafe motion (pressing the wall,
// going back). While in control the user steers at the centreline ahead; it
// hands back once the lumen is seen near the centre and the motion is safe.
// The user is the one privileged party: it sees the pose and the centreline,
// as a person sees the whole screen and knows the anatomy.
#ifndef COLONSIM_CONTROL_SUPERVISOR_H_
#define COLONSIM_CONTROL_SUPERVISOR_H_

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
};
SupervisionConfig SupervisionConfigFromYaml(const Config& cfg);

class Supervisor {
 public:
  enum class Mode { kAutonomous = 0, kOverride = 1, kDemanded = 2 };

  // search_steps: the controller's patience without a lumen (see the config)
  Supervisor(const SupervisionConfig& config, int search_steps)
      : config_(config), search_steps_(search_steps) {}

  // a new episode: autonomous, counters zero
  void Reset();
  // the action to apply after the controller proposed `autonomous` for the
  // env's current state; switches between the controller and the user
  env::Action Filter(const env::ColonEnv& env, const env::Action& autonomous);

  Mode mode() const { return mode_; }
  int overrides() const { return overrides_; }
  int demands() const { return demands_; }

 private:
  env::Action UserAction(const env::ColonEnv& env) const;
  bool Unsafe(const env::EnvInfo& info, double behind_mm) const;

  SupervisionConfig config_;
  int search_steps_;
  Mode mode_ = Mode::kAutonomous;
  int lost_steps_ = 0;
  int overrides_ = 0;
  int demands_ = 0;
};

}  // namespace colonsim::control

#endif  // COLONSIM_CONTROL_SUPERVISOR_H_
