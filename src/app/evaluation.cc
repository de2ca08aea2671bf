#include "colonsim/app/evaluation.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "colonsim/app/plots.h"
#include "colonsim/app/video.h"
#include "colonsim/control/network_policy.h"
#include "colonsim/common/error.h"
#include "colonsim/common/progress.h"
#include "colonsim/common/thread_pool.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/stats.h"
#include "colonsim/metrics/report.h"

namespace colonsim::app {
namespace fs = std::filesystem;

std::unique_ptr<control::Controller> MakeController(const std::string& spec, const Config& root) {
  // both sections are read whatever the spec, so a config is checked the same way for every controller
  const auto rb_config = control::RuleBasedFromConfig(root.Section("rule_based"));
  const auto oracle_config = control::OracleFromConfig(root.Section("oracle"));
  const bool deterministic = control::PolicyFromConfig(root.Section("policy")).deterministic;
  if (spec == "rule-based") return std::make_unique<control::RuleBasedController>(rb_config);
  if (spec == "random") return std::make_unique<control::RandomController>();
  if (spec == "oracle") return std::make_unique<control::OracleController>(oracle_config);
  if (spec == "oracle-steering") {  // the oracle's steering under the env's insertion rule, as a policy acts
    auto steering = oracle_config;
    steering.detector_insertion = true;
    return std::make_unique<control::OracleController>(steering);
  }
  if (spec.rfind("policy:", 0) == 0) {
    auto policy = control::LoadPolicyController(spec.substr(7), deterministic);
    const int frame_px = env::FromConfig(root).image_size;
    if (policy->frame_size_px() != frame_px)
      throw Error("controller '" + spec + "': the network takes " + std::to_string(policy->frame_size_px()) +
                  " px frames but the camera gives " + std::to_string(frame_px) + " px; set env.image_size: " +
                  std::to_string(policy->frame_size_px()) + " in the config (as in the run's config.yaml)");
    return policy;
  }
  throw Error("controller '" + spec + "': unknown (use rule-based, random, oracle, oracle-steering or policy:PATH)");
}

Config LoadRootConfig(const std::string& path) {
  if (path.empty()) {
    const std::string fallback = std::string(COLONSIM_ROOT) + "/configs/env.yaml";
    return fs::exists(fallback) ? Config::LoadFile(fallback) : Config();
  }
  return Config::LoadFile(path);
}

void ReadWholeConfig(const Config& root) {
  env::FromConfig(root);
  MakeController("rule-based", root);  // the rule_based and policy sections
  control::SupervisionFromConfig(root.Section("supervision"));
  geometry::FromConfig(root.Section("colon"));
}

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

namespace {

metrics::EpisodeEnd ToMetricsEnd(env::EndReason r) {
  switch (r) {
    case env::EndReason::kCaecum: return metrics::EpisodeEnd::kCaecum;
    case env::EndReason::kBackAtStart: return metrics::EpisodeEnd::kBackAtStart;
    case env::EndReason::kFailure: return metrics::EpisodeEnd::kFailure;
    case env::EndReason::kHorizon:
    case env::EndReason::kNone: break;
  }
  return metrics::EpisodeEnd::kHorizon;
}

metrics::StepRecord Record(const env::ColonEnv& env, const env::Action& a, double reward) {
  const env::EnvInfo& info = env.info();
  metrics::StepRecord s;
  s.time_s = info.time_s;
  s.tip_mm = info.tip.position_mm;
  s.center_mm = env.world().capsule_center_mm();
  s.tip_orientation = info.tip.orientation;
  s.detected = info.lumen.detected;
  s.ld = info.lumen.ld;
  s.action[0] = static_cast<int>(std::lround(a.pitch));
  s.action[1] = static_cast<int>(std::lround(a.yaw));
  s.action[2] = static_cast<int>(std::lround(a.roll));
  s.reward = reward;
  s.max_wall_displacement_mm = info.wall.max_displacement_mm;
  s.perforations = info.wall.perforations;
  s.escapes = info.wall.escapes;
  s.progress = info.progress;
  s.insertion_mm_s = info.insertion_mm_s;
  s.light = info.light;
  return s;
}

// the independent containment check, by brute force over every triangle of
// the deformed wall: the capsule's centre, its front cap's centre and the
// camera each enclosed by it (winding number, so a place where the pushed wall
// has folded through another part of itself still counts as enclosed, which
// ray parity would call outside)
bool OutsideWall(const env::ColonEnv& env) {
  const auto& mesh = env.model().mesh;
  const auto& surface = env.world().surface_vertices_mm();
  const geometry::Pose tip = env.info().tip;
  const Eigen::Vector3d center = env.world().capsule_center_mm();
  const auto& capsule = env.config().physics.capsule;
  const double front_cap_mm = 0.5 * (capsule.length_mm - capsule.diameter_mm);
  for (const Eigen::Vector3d& p : {center, Eigen::Vector3d(center + front_cap_mm * tip.Forward()), tip.position_mm})
    if (std::abs(geometry::WindingNumber(mesh, surface, p)) < 0.5) return true;
  return false;
}

}  // namespace

metrics::Episode RunEpisode(env::ColonEnv& env, control::Controller& controller, int index, uint64_t seed,
                            const std::atomic<bool>* stop,
                            const std::function<void(const env::ColonEnv&)>& on_step,
                            control::Supervisor* supervisor, bool check_inside) {
  const auto t0 = std::chrono::steady_clock::now();
  metrics::Episode ep;
  ep.index = index;
  ep.seed = seed;
  ep.centerline_mm = env.model().centerline.length_mm();
  ep.dt_s = env.config().dt_s();
  ep.steps.reserve(std::min(env.config().horizon_steps, 20000));
  env.Reset(seed);
  controller.Reset(seed);
  if (supervisor) supervisor->Reset(seed);
  for (;;) {
    if (stop && stop->load()) {
      ep.end = metrics::EpisodeEnd::kInterrupted;
      break;
    }
    // the controller acts every step, also while the user drives, so a
    // policy's memory keeps up with what it sees
    env::Action a = controller.ActOn(env);
    if (supervisor) a = supervisor->Filter(env, a);
    const env::StepResult r = env.Step(a);
    ep.steps.push_back(Record(env, a, r.reward));
    if (check_inside) ep.steps.back().outside = OutsideWall(env) ? 1 : 0;
    if (supervisor) ep.steps.back().supervision = static_cast<int>(supervisor->mode());
    if (on_step) on_step(env);
    if (r.done) {
      ep.end = ToMetricsEnd(r.end);
      break;
    }
  }
  ep.wall_clock_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ep;
}

namespace {

// every worker's env, controller and (when supervised) simulated user and
// supervisor; index t belongs to pool thread t
struct Workers {
  std::vector<std::unique_ptr<env::ColonEnv>> envs;
  std::vector<std::unique_ptr<control::Controller>> controllers;
  std::vector<std::unique_ptr<control::SimulatedUser>> users;
  std::vector<std::unique_ptr<control::Supervisor>> supervisors;
};

// one worker per episode up to req.threads. All are built here, on the
// calling thread: a Config (and yaml-cpp under it) must not be read from two
// threads at once. A bad controller fails before any episode runs.
Workers BuildWorkers(const EvalRequest& req, const Config& root,
                     const std::shared_ptr<const geometry::ColonModel>& model, const env::EnvConfig& env_config) {
  const int threads = std::max(1, std::min(req.threads, req.episodes));
  Workers w;
  const control::SupervisionConfig sup = control::SupervisionFromConfig(root.Section("supervision"));
  for (int t = 0; t < threads; ++t) {
    w.controllers.push_back(req.make_controller ? req.make_controller() : MakeController(req.controller, root));
    w.envs.push_back(std::make_unique<env::ColonEnv>(model, env_config));
    if (!req.supervised) continue;
    w.users.push_back(std::make_unique<control::SimulatedUser>(sup, env_config.dt_s()));
    w.supervisors.push_back(
        std::make_unique<control::Supervisor>(w.users.back().get(), control::SearchSteps(sup, req.controller)));
  }
  return w;
}

void CreateOutDir(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || access(out_dir.c_str(), W_OK) != 0)
    throw Error("--out " + out_dir + ": cannot create or write the folder (" + ec.message() +
                "); choose a writable place");
}

// what the pool's threads share; `mu` guards done, finished, paths, result
// and error
struct EvalRun {
  EvalRun(const EvalRequest& request, const env::EnvConfig& env_cfg, metrics::RunInfo run_info)
      : req(request),
        env_config(env_cfg),
        info(std::move(run_info)),
        done(request.episodes),
        finished(request.episodes, false),
        paths(request.episodes) {}

  const EvalRequest& req;
  const env::EnvConfig& env_config;
  const metrics::RunInfo info;
  std::vector<metrics::EpisodeMetrics> done;
  std::vector<bool> finished;
  std::vector<std::vector<Eigen::Vector3d>> paths;  // the camera's, for the plot
  std::mutex mu;
  std::atomic<int> next{0};  // the next episode to start
  std::atomic<int64_t> steps_done{0};
  // a worker's error ends the run: the others stop after their episode, what
  // finished is kept, and the error is raised by Evaluate
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  EvalResult result;
  const std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
};

// episodes.csv and summary.json of the finished episodes, and run.result;
// the caller holds run.mu or has joined the workers
void WriteRunFiles(EvalRun& run) {
  std::vector<metrics::EpisodeMetrics> kept;
  for (int k = 0; k < run.req.episodes; ++k)
    if (run.finished[k]) kept.push_back(run.done[k]);
  metrics::WriteEpisodesCsv((fs::path(run.req.out_dir) / "episodes.csv").string(), kept);
  run.result.summary = metrics::Summarize(kept);
  // episodes run in parallel: the run took the elapsed time, not their sum
  run.result.summary.timing.total_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
  run.result.summary.timing.steps_per_s =
      run.result.summary.timing.total_steps / run.result.summary.timing.total_wall_s;
  metrics::WriteSummaryJson((fs::path(run.req.out_dir) / "summary.json").string(), run.result.summary, run.info);
  run.result.episodes = kept;
}

// worker t: takes the next episode until none is left, the run stops or
// another worker failed; each finished episode's files are written at once.
// `after_step` (may be empty) runs after each of its steps.
void RunEpisodes(EvalRun& run, Workers& workers, int t, const std::atomic<bool>* stop,
                 const std::function<void()>& after_step) {
  const EvalRequest& req = run.req;
  env::ColonEnv& env = *workers.envs[t];
  control::Controller& controller = *workers.controllers[t];
  for (int k = run.next++; k < req.episodes; k = run.next++) {
    if ((stop && stop->load()) || run.failed) return;
    std::unique_ptr<VideoWriter> video;
    if (req.video && k == 0)
      video = std::make_unique<VideoWriter>((fs::path(req.out_dir) / "episode_0").string(), req.video_size,
                                            run.env_config.control_hz);
    auto on_step = [&](const env::ColonEnv& e) {
      ++run.steps_done;
      if (after_step) after_step();
      if (!video) return;
      char caption[96];
      std::snprintf(caption, sizeof caption, "%s  t %.1f s  progress %.0f%%", req.controller.c_str(),
                    e.info().time_s, 100 * e.info().progress);
      video->Write(const_cast<env::ColonEnv&>(e).RenderView(req.video_size), e.info().lumen,
                   run.env_config.image_size, caption);
    };
    const uint64_t seed = env::EpisodeSeed(req.seed, 0, k);
    metrics::Episode ep =
        RunEpisode(env, controller, k, seed, stop, on_step, req.supervised ? workers.supervisors[t].get() : nullptr,
                   req.check_inside);
    if (ep.end == metrics::EpisodeEnd::kInterrupted) return;
    metrics::WriteTrajectoryCsv(metrics::TrajectoryPath(req.out_dir, k), ep.steps);
    std::lock_guard<std::mutex> lock(run.mu);
    run.done[k] = metrics::ComputeMetrics(ep);
    run.finished[k] = true;
    for (const auto& s : ep.steps) run.paths[k].push_back(s.tip_mm);
    WriteRunFiles(run);
  }
}

void Worker(EvalRun& run, Workers& workers, int t, const std::atomic<bool>* stop,
            const std::function<void()>& after_step) {
  try {
    RunEpisodes(run, workers, t, stop, after_step);
  } catch (...) {
    std::lock_guard<std::mutex> lock(run.mu);
    if (!run.error) run.error = std::current_exception();
    run.failed = true;
  }
}

// the status line, when due or at the end (every 0.5 s on a terminal, every
// 10 s in a log, and once at the end); returns whether the run has ended:
// all episodes finished, stopped or failed
bool ShowStatus(EvalRun& run, StatusLine& status, const std::string& colon, const std::atomic<bool>* stop) {
  const EvalRequest& req = run.req;
  std::lock_guard<std::mutex> lock(run.mu);
  int n = 0, ok = 0;
  int64_t finished_steps = 0;
  for (int k = 0; k < req.episodes; ++k)
    if (run.finished[k])
      ++n, ok += run.done[k].success > 0, finished_steps += static_cast<int64_t>(run.done[k].steps);
  const bool last = n == req.episodes || (stop && stop->load()) || run.failed;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
  if (!last && !status.Due(el)) return false;
  const double rate = run.steps_done / std::max(el, 1e-9);
  // remaining work: the finished episodes' mean length, or the horizon
  const double per_episode = n ? double(finished_steps) / n : run.env_config.horizon_steps;
  const double eta = rate > 0 ? (req.episodes - n) * per_episode / rate : NAN;
  char line[512];
  std::snprintf(line, sizeof line, "[eval %s on %s] episodes %d/%d  success %d  steps %lld  %.0f steps/s  ETA %s",
                req.controller.c_str(), colon.c_str(), n, req.episodes, ok,
                static_cast<long long>(run.steps_done.load()), rate, FormatEta(eta).c_str());
  status.Print(el, line);
  return last;
}

// the episodes on one pool thread each; thread 0 (the caller) also keeps the
// status line, from its own steps and, once it has no episode left, every
// 100 ms until the run has ended
void RunOnPool(EvalRun& run, Workers& workers, const std::string& colon, const std::atomic<bool>* stop) {
  StatusLine status(/*tty_every_s=*/0.5, /*log_every_s=*/10.0);
  auto status_if_due = [&] {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
    if (status.Due(el)) ShowStatus(run, status, colon, stop);
  };
  ThreadPool pool(static_cast<int>(workers.envs.size()));
  pool.RunOnEach([&](int t) {
    if (t != 0) {
      Worker(run, workers, t, stop, nullptr);
      return;
    }
    Worker(run, workers, 0, stop, status_if_due);
    while (!ShowStatus(run, status, colon, stop)) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  });
  status.Finish();
}

// trajectory.png: the camera paths of the first 8 finished episodes
void PlotFinishedPaths(const EvalRun& run, const geometry::ColonModel& model) {
  std::vector<std::vector<Eigen::Vector3d>> kept_paths;
  std::vector<std::string> labels;
  for (int k = 0; k < run.req.episodes && kept_paths.size() < 8; ++k)
    if (run.finished[k]) {
      kept_paths.push_back(run.paths[k]);
      labels.push_back("episode " + std::to_string(k) + " (" + metrics::EndName(run.done[k].end) + ")");
    }
  PlotTrajectories((fs::path(run.req.out_dir) / "trajectory.png").string(), model, kept_paths, labels,
                   run.req.controller + " on " + model.name);
}

}  // namespace

EvalResult Evaluate(const EvalRequest& req, const Config& root, const std::atomic<bool>* stop) {
  if (req.episodes < 1) throw Error("--episodes " + std::to_string(req.episodes) + ": must be at least 1");
  const auto model = std::make_shared<const geometry::ColonModel>(geometry::LoadNamedColon(req.colon, req.centerline, geometry::FromConfig(root.Section("colon"))));
  const env::EnvConfig env_config = env::FromConfig(root);
  Workers workers = BuildWorkers(req, root, model, env_config);
  root.CheckAllUsed();
  CreateOutDir(req.out_dir);

  metrics::RunInfo info;
  info.controller = req.controller;
  info.colon = model->name;
  info.config = root.Dump();
  EvalRun run(req, env_config, std::move(info));
  RunOnPool(run, workers, model->name, stop);
  WriteRunFiles(run);
  if (run.error) std::rethrow_exception(run.error);
  run.result.interrupted = stop && stop->load();
  PlotFinishedPaths(run, *model);
  return run.result;
}

}  // namespace colonsim::app
