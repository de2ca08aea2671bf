#include "colonsim/app/teleop.h"

#include <fcntl.h>
#include <linux/joystick.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "colonsim/app/evaluation.h"
#include "colonsim/app/plots.h"
#include "colonsim/common/error.h"
#include "colonsim/env/env_config.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/geometry/io.h"
#include "colonsim/metrics/report.h"

namespace colonsim::app {
namespace fs = std::filesystem;

// ---------------------------------------------------------------- HumanUser

namespace {
// cv::waitKeyEx codes of the arrow keys (GTK and Qt backends on X11)
constexpr int kLeft = 65361, kUp = 65362, kRight = 65363, kDown = 65364;
constexpr double kJoyDead = 0.5;  // stick deflection that counts as a command
int JoyStep(double v) { return v > kJoyDead ? 1 : v < -kJoyDead ? -1 : 0; }
}  // namespace

bool HumanUser::OnKey(int key) {
  // pitch +1 turns the view down, yaw +1 to the right (as the env's axes)
  auto hold = [this](int axis, int value) {
    (axis == 0 ? pitch_ : axis == 1 ? yaw_ : roll_) = value;
    latch_[axis] = kLatchSteps;
  };
  switch (key) {
    case kUp: case 'i': hold(0, -1); return true;
    case kDown: case 'k': hold(0, 1); return true;
    case kLeft: case 'j': hold(1, -1); return true;
    case kRight: case 'l': hold(1, 1); return true;
    case 'a': hold(2, -1); return true;
    case 'd': hold(2, 1); return true;
    case 'w': inserting_ = !inserting_; return true;
    case ' ': Toggle(); return true;
    default: return false;
  }
}

void HumanUser::OnJoystick(double x, double y, double twist, bool take_pressed, bool insert_pressed) {
  joy_[0] = y, joy_[1] = x, joy_[2] = twist;
  if (take_pressed) Toggle();
  if (insert_pressed) inserting_ = !inserting_;
}

void HumanUser::Toggle() {
  // one key both ways: take control when the controller drives, give it back
  // when the user does
  (in_control_ ? give_ : take_) = true;
}

bool HumanUser::Overrides(const env::ColonEnv&) {
  const bool take = take_;
  take_ = give_ = false;
  return take;
}

void HumanUser::TakeOver() {
  in_control_ = true;
  inserting_ = false;  // the person starts the push; taking over is not pushing
  take_ = false;
}

env::Action HumanUser::Steer(const env::ColonEnv&) {
  env::Action a;
  int* axis[3] = {&pitch_, &yaw_, &roll_};
  double* out[3] = {&a.pitch, &a.yaw, &a.roll};
  for (int k = 0; k < 3; ++k) {
    const int joy = JoyStep(joy_[k]);
    *out[k] = joy != 0 ? joy : latch_[k] > 0 ? *axis[k] : 0;
    if (latch_[k] > 0) --latch_[k];
  }
  // not inserting, the capsule holds its place while the person looks round
  a.insertion = inserting_ ? env::Action::Insertion::kPush : env::Action::Insertion::kHold;
  return a;
}

bool HumanUser::HandsBack(const env::ColonEnv&) {
  const bool give = give_;
  give_ = false;
  if (give) in_control_ = false;
  return give;
}

// ------------------------------------------------------------------- window

namespace {

// a Linux joystick (/dev/input/js*), read without blocking
class Joystick {
 public:
  explicit Joystick(const std::string& device) {
    std::string path = device;
    if (path.empty())
      for (int k = 0; k < 4 && path.empty(); ++k)
        if (fs::exists("/dev/input/js" + std::to_string(k))) path = "/dev/input/js" + std::to_string(k);
    if (path.empty()) return;
    fd_ = open(path.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd_ < 0 && !device.empty()) throw Error("--joystick " + device + ": cannot open it (permissions?)");
    if (fd_ >= 0) std::fprintf(stderr, "[teleop] joystick %s\n", path.c_str());
  }
  ~Joystick() {
    if (fd_ >= 0) close(fd_);
  }
  // drains the pending events into the user
  void Poll(HumanUser* user) {
    if (fd_ < 0) return;
    bool take = false, insert = false;
    for (js_event e; read(fd_, &e, sizeof e) == sizeof e;) {
      const int type = e.type & ~JS_EVENT_INIT;
      if (type == JS_EVENT_AXIS && e.number < 4) axes_[e.number] = e.value / 32767.0;
      if (type == JS_EVENT_BUTTON && e.value == 1 && !(e.type & JS_EVENT_INIT)) {
        take |= e.number == 0;
        insert |= e.number == 1;
      }
    }
    user->OnJoystick(axes_[0], axes_[1], axes_[2] != 0 ? axes_[2] : axes_[3], take, insert);
  }

 private:
  int fd_ = -1;
  double axes_[4] = {0, 0, 0, 0};
};

// the supervision screen: the view with the lumen overlay, a status line,
// "supervision" while the user drives, and the keys
cv::Mat Screen(env::ColonEnv& env, int view_size, const control::Supervisor& sup, const HumanUser& user,
               const std::string& controller) {
  Image view = env.RenderView(view_size);
  vision::DrawLumenOverlay(view, env.info().lumen, env.config().image_size);
  cv::Mat rgb(view.height, view.width, CV_8UC3, view.rgb.data()), bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  // the agent's 128 px shown 4x, pixels kept sharp
  if (view_size < 512) cv::resize(bgr, bgr, cv::Size(512, 512), 0, 0, cv::INTER_NEAREST);
  const int w = bgr.cols;
  const double font = w / 1100.0;
  const int thick = std::max(1, w / 400);
  char status[160];
  const env::EnvInfo& info = env.info();
  // "policy:assets/policies/dvc_c0.ckpt" -> "dvc_c0": the status line fits
  const std::string who =
      controller.rfind("policy:", 0) == 0 ? fs::path(controller.substr(7)).stem().string() : controller;
  std::snprintf(status, sizeof status, "%s  t %.1f s  progress %.0f%%  wall %.0f mm  %s", who.c_str(),
                info.time_s, 100 * info.progress, info.wall.max_displacement_mm,
                user.inserting() ? "inserting" : "");
  cv::putText(bgr, status, cv::Point(w / 40, w / 24), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255),
              thick, cv::LINE_AA);
  cv::putText(bgr, "arrows steer  a/d roll  w insert  space take/give  v 128/1024  q quit",
              cv::Point(w / 40, w / 12), cv::FONT_HERSHEY_SIMPLEX, 0.8 * font, cv::Scalar(200, 200, 200), 1,
              cv::LINE_AA);
  // the paper's cue that manual control is on (above the detector's LD)
  if (sup.mode() != control::Supervisor::Mode::kAutonomous) {
    const char* why = sup.mode() == control::Supervisor::Mode::kDemanded ? "supervision" : "supervision (override)";
    cv::putText(bgr, why, cv::Point(w / 20, w * 4 / 5), cv::FONT_HERSHEY_SIMPLEX, 2.4 * font,
                cv::Scalar(0, 0, 255), 2 * thick, cv::LINE_AA);
  }
  return bgr;
}

}  // namespace

void RunTeleop(const TeleopOptions& opt, const Config& root, const std::atomic<bool>* stop) {
  if (opt.out_dir.empty()) throw Error("--out: give a folder for the run's log");
  if (opt.view_size != 128 && opt.view_size != 1024)
    throw Error("--view " + std::to_string(opt.view_size) + ": use 128 or 1024");
  if (opt.max_steps < 0) throw Error("--max-steps: must be >= 0");
  const auto model = std::make_shared<const geometry::ColonModel>(geometry::LoadNamedColon(opt.colon, "", geometry::FromConfig(root.Section("colon"))));
  env::EnvConfig env_config = env::FromConfig(root);
  if (opt.max_steps > 0) env_config.horizon_steps = std::min(env_config.horizon_steps, opt.max_steps);
  auto controller = MakeController(opt.controller, root);
  const auto sup_config = control::SupervisionFromConfig(root.Section("supervision"));
  root.CheckAllUsed();
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec || access(opt.out_dir.c_str(), W_OK) != 0)
    throw Error("--out " + opt.out_dir + ": cannot create or write the folder; choose a writable place");
  if (!getenv("DISPLAY") && !getenv("WAYLAND_DISPLAY"))
    throw Error("teleop needs a display (DISPLAY is not set); hint: run it under xvfb-run to test headless");

  env::ColonEnv env(model, env_config);
  HumanUser user;
  Joystick joystick(opt.joystick);
  control::Supervisor sup(&user, control::SearchSteps(sup_config, opt.controller));
  const std::string window = "colonsim teleop";
  cv::namedWindow(window, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);  // no toolbar
  int view_size = opt.view_size;
  std::atomic<bool> quit{false};  // RunEpisode's stop flag
  const auto dt = std::chrono::duration<double>(env_config.dt_s());
  auto next = std::chrono::steady_clock::now();

  auto on_step = [&](const env::ColonEnv&) {
    cv::imshow(window, Screen(env, view_size, sup, user, opt.controller));
    // wait out the rest of the control period, reading keys meanwhile
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(dt);
    for (;;) {
      const auto left = std::chrono::duration<double, std::milli>(next - std::chrono::steady_clock::now()).count();
      const int key = cv::waitKeyEx(opt.realtime ? std::max(1, static_cast<int>(left)) : 1);
      if (key == 'q' || key == 27) quit = true;
      if (key == 'v') view_size = view_size == 128 ? 1024 : 128;
      if (key >= 0) user.OnKey(key);
      if (!opt.realtime || std::chrono::steady_clock::now() >= next) break;
    }
    if (!opt.realtime) next = std::chrono::steady_clock::now();
    joystick.Poll(&user);
    // q ends the episode as an interrupted one, as Ctrl-C does
    if (stop && stop->load()) quit = true;
  };
  std::fprintf(stderr, "[teleop] %s on %s: arrows steer, a/d roll, w insert, space take/give control, "
                       "v 128/1024, q quit\n", opt.controller.c_str(), model->name.c_str());
  metrics::Episode ep = RunEpisode(env, *controller, 0, env::EpisodeSeed(opt.seed, 0, 0), &quit, on_step, &sup);
  cv::destroyWindow(window);

  // the log, as eval writes it
  metrics::WriteTrajectoryCsv(metrics::TrajectoryPath(opt.out_dir, 0), ep.steps);
  const metrics::EpisodeMetrics m = metrics::ComputeMetrics(ep);
  metrics::WriteEpisodesCsv((fs::path(opt.out_dir) / "episodes.csv").string(), {m});
  metrics::RunInfo run;
  run.controller = opt.controller + " + person";
  run.colon = model->name;
  run.config = root.Dump();
  metrics::WriteSummaryJson((fs::path(opt.out_dir) / "summary.json").string(), metrics::Summarize({m}), run);
  std::vector<Eigen::Vector3d> path;
  for (const auto& s : ep.steps) path.push_back(s.tip_mm);
  PlotTrajectories((fs::path(opt.out_dir) / "trajectory.png").string(), *model, {path},
                   {std::string("teleop (") + metrics::EndName(m.end) + ")"}, opt.controller + " + person on " + model->name);
  std::printf("teleop: %d steps, %s, overrides %d, demanded %d, manual %.0f%% of the time -> %s\n",
              static_cast<int>(ep.steps.size()), metrics::EndName(m.end), sup.overrides(), sup.demands(),
              100 * m.manual_time_fraction, opt.out_dir.c_str());
}

}  // namespace colonsim::app
