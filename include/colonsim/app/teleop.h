// Teleoperation for a person: the paper's supervision screen (its figure on
// manual supervision) in an OpenCV window. The live camera (128 px, as the
// agent sees it, or 1024), the detected lumen as a green point, and
// "supervision" written on screen while manual control is on. The keyboard
// (or a Linux joystick) steers; one key takes control and gives it back.
// The run is logged like an evaluation.
#ifndef COLONSIM_APP_TELEOP_H_
#define COLONSIM_APP_TELEOP_H_

#include <atomic>
#include <string>

#include "colonsim/common/config.h"
#include "colonsim/control/supervisor.h"

namespace colonsim::app {

// --------------------------------------------------------------- the person

// the person at the keys, as the supervision protocol's user: key presses
// and joystick events go in, the protocol asks as for a simulated user
class HumanUser : public control::User {
 public:
  // a key from cv::waitKeyEx: arrows steer, a/d roll, w starts and stops
  // insertion, space takes or gives back control; returns false for keys
  // it does not use (the window handles those)
  bool OnKey(int key);
  // a joystick's state: axes in [-1, 1] (x yaw, y pitch, twist roll), and
  // presses of its take/give button and its insertion button
  void OnJoystick(double x, double y, double twist, bool take_pressed, bool insert_pressed);

  bool Overrides(const env::ColonEnv& env) override;
  void TakeOver() override;
  env::Action Steer(const env::ColonEnv& env) override;
  bool HandsBack(const env::ColonEnv& env) override;

  bool in_control() const { return in_control_; }
  bool inserting() const { return inserting_; }

 private:
  static constexpr int kLatchSteps = 5;  // a key press holds its command 1/6 s (autorepeat refreshes it)
  void Toggle();
  bool in_control_ = false, inserting_ = false;
  bool take_ = false, give_ = false;   // requests waiting for the protocol
  int pitch_ = 0, yaw_ = 0, roll_ = 0;  // the latched key command
  int latch_[3] = {0, 0, 0};            // steps each axis still holds
  double joy_[3] = {0, 0, 0};           // pitch, yaw, roll from the joystick
};

// -------------------------------------------------------------- the window

struct TeleopOptions {
  std::string colon = "C1";            // C0..C3 or a mesh path
  std::string controller = "rule-based";
  std::string out_dir;                 // the log: episodes.csv, trajectory_0.csv, summary.json
  uint64_t seed = 0;
  int view_size = 128;                 // 128 (the agent's view) or 1024; the v key toggles
  int max_steps = 0;                   // end after this many steps (0: the env's horizon)
  bool realtime = true;                // pace the loop at the control rate
  std::string joystick;                // a /dev/input/js* device; empty: the first one present
};

// opens the window and runs one episode until it ends, q/Esc or `stop`;
// writes the log as it ends; throws Error when no display can be opened
void RunTeleop(const TeleopOptions& options, const Config& root, const std::atomic<bool>* stop);

}  // namespace colonsim::app

#endif  // COLONSIM_APP_TELEOP_H_
