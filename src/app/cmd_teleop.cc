// colonsim teleop --colon C1 [--controller rule-based|policy:PATH] --out DIR
//                 [--view 128|1024] [--max-steps N] [--joystick /dev/input/jsK]
// A window for a person to supervise a controller (the paper's supervision
// screen) or to drive; the run is logged like an evaluation.
#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/app/teleop.h"

namespace colonsim::app {

void AddTeleopCommand(CLI::App& app) {
  struct Args {
    TeleopOptions opt;
    std::string config;
    bool fast = false;
  };
  auto a = std::make_shared<Args>();
  auto* t = app.add_subcommand("teleop", "A window to supervise a controller by keyboard or joystick "
                                         "(arrows steer, a/d roll, w insert, space take/give control, v view, q quit)");
  t->add_option("--colon", a->opt.colon, "C0..C3 or a mesh path")->capture_default_str();
  t->add_option("--controller", a->opt.controller, "rule-based | random | policy:PATH")->capture_default_str();
  t->add_option("--out", a->opt.out_dir, "folder for the run's log (eval's files)")->required();
  t->add_option("--seed", a->opt.seed, "episode seed")->capture_default_str();
  t->add_option("--view", a->opt.view_size, "camera shown: 128 (the agent's) or 1024")->capture_default_str();
  t->add_option("--max-steps", a->opt.max_steps, "end after this many steps (0: the horizon)")->capture_default_str();
  t->add_option("--joystick", a->opt.joystick, "joystick device (default: the first /dev/input/js* present)");
  t->add_option("--config", a->config, "YAML config (default configs/env.yaml)");
  t->add_flag("--fast", a->fast, "do not pace the loop at the control rate (for scripted tests)");
  t->callback([a] {
    a->opt.realtime = !a->fast;
    InstallStopHandler("the finished episodes are kept in " + a->opt.out_dir);
    RunTeleop(a->opt, LoadRootConfig(a->config), &StopRequested());
  });
}

}  // namespace colonsim::app
