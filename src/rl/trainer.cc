#include "colonsim/rl/trainer.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "colonsim/common/csv.h"
#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"
#include "colonsim/common/progress.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/nn/checkpoint.h"
#include "colonsim/rl/learner.h"
#include "colonsim/rl/rollout.h"

namespace colonsim::rl {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// the trainer's counters and RNGs at a checkpoint
struct State {
  int stage = 0;
  int64_t steps = 0, stage_steps = 0, iteration = 0, episodes = 0, segment = 0, curve_rows = 0;
  int64_t kept_steps = -1;  // the newest checkpoint kept by keep_checkpoint_every_steps
  std::string collect_rng, learn_rng;
};

nlohmann::json ToJson(const State& s) {
  return {{"stage", s.stage},           {"steps", s.steps},     {"stage_steps", s.stage_steps},
          {"iteration", s.iteration},   {"episodes", s.episodes}, {"segment", s.segment},
          {"curve_rows", s.curve_rows}, {"kept_steps", s.kept_steps}, {"collect_rng", s.collect_rng},
          {"learn_rng", s.learn_rng}};
}

State FromJson(const nlohmann::json& j) {
  State s;
  s.stage = j.at("stage");
  s.steps = j.at("steps");
  s.stage_steps = j.at("stage_steps");
  s.iteration = j.at("iteration");
  s.episodes = j.at("episodes");
  s.segment = j.at("segment");
  s.curve_rows = j.at("curve_rows");
  s.kept_steps = j.value("kept_steps", int64_t{-1});  // optional: a state without it has kept none
  s.collect_rng = j.at("collect_rng");
  s.learn_rng = j.at("learn_rng");
  return s;
}

std::string ReadRunFile(const std::string& path) { return ReadFile(path, "run file"); }

// the step count in a checkpoint's name "step_N" (latest.txt holds it)
int64_t StepsOf(const std::string& name, const std::string& latest_path) {
  int64_t steps = 0;
  if (name.rfind("step_", 0) != 0 || !ParseInt64(std::string_view(name).substr(5), &steps))
    throw Error("run file " + latest_path + ": '" + name + "' is not a checkpoint name step_N; hint: put the " +
                "newest checkpoints/step_N name in it, or delete it to restart the run");
  return steps;
}

// a copy of `from` at `to`, replacing it; Error naming both on failure
void CopyRunFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec)
    throw Error("cannot copy " + from.string() + " to " + to.string() + ": " + ec.message() +
                "; hint: check that the folder is writable and the disk not full");
}

std::vector<std::shared_ptr<const geometry::ColonModel>> StageColons(const Stage& st) {
  std::vector<std::shared_ptr<const geometry::ColonModel>> out;
  for (const auto& c : st.colons) {
    try {
      out.push_back(std::make_shared<const geometry::ColonModel>(geometry::LoadNamedColon(c)));
    } catch (const Error& e) {
      throw Error("stage '" + st.name + "': colon " + c + ": " + e.what());
    }
  }
  for (int k = 0; k < st.generated; ++k) {
    geometry::GeneratorParams p;
    p.seed = st.generated_seed0 + k;
    p.complexity = st.generated <= 1 ? st.complexity_lo
                                     : st.complexity_lo + (st.complexity_hi - st.complexity_lo) * k / (st.generated - 1);
    out.push_back(std::make_shared<const geometry::ColonModel>(
        geometry::GenerateColon(p, "gen" + std::to_string(p.seed))));
  }
  return out;
}

const char* kCurveHeader =
    "steps,stage,episodes,reward_norm,success,episode_length,progress,back_at_start,failure,perforations,"
    "policy_loss,value_loss,entropy,"
    "approx_kl,clip_fraction,grad_norm,learning_rate,steps_per_s,env_s,infer_s,learn_s\n";

std::string CurveLine(const CurveRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld,%d,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.1f,%.3f,%.3f,%.3f\n",
                static_cast<long long>(r.steps), r.stage, static_cast<long long>(r.episodes), r.reward_norm,
                r.success, r.episode_length, r.progress, r.back_at_start, r.failure, r.perforations, r.policy_loss, r.value_loss, r.entropy, r.approx_kl,
                r.clip_fraction, r.grad_norm, r.learning_rate, r.steps_per_s, r.env_s, r.infer_s, r.learn_s);
  return buf;
}

}  // namespace

std::vector<CurveRow> ReadCurve(const std::string& path) {
  const CsvFile f = CsvFile::Read(path, "learning curve", "expected the learning_curve.csv of a colonsim train run");
  // columns by name, so curves written before a column was added still read
  std::vector<CurveRow> rows(f.num_rows());
  for (size_t i = 0; i < rows.size(); ++i) {
    auto get = [&](const char* name) {
      const int c = f.FindColumn(name);
      return c < 0 ? NAN : f.Double(i, c);
    };
    auto count = [&](const char* name) { return f.Int(i, f.Column(name)); };
    CurveRow& r = rows[i];
    r.steps = count("steps");
    r.stage = static_cast<int>(count("stage"));
    r.episodes = count("episodes");
    r.reward_norm = get("reward_norm"), r.success = get("success"), r.episode_length = get("episode_length");
    r.progress = get("progress"), r.back_at_start = get("back_at_start"), r.failure = get("failure");
    r.perforations = get("perforations"), r.policy_loss = get("policy_loss"), r.value_loss = get("value_loss");
    r.entropy = get("entropy"), r.approx_kl = get("approx_kl"), r.clip_fraction = get("clip_fraction");
    r.grad_norm = get("grad_norm"), r.learning_rate = get("learning_rate"), r.steps_per_s = get("steps_per_s");
    r.env_s = get("env_s"), r.infer_s = get("infer_s"), r.learn_s = get("learn_s");
  }
  return rows;
}

void Train(const TrainOptions& opt, const std::atomic<bool>* stop,
           const std::function<void(const std::string&)>& on_checkpoint) {
  TrainConfig cfg = LoadTrainConfig(opt.config_path);
  if (opt.seed_override >= 0) cfg.ppo.seed = static_cast<uint64_t>(opt.seed_override);
  const PpoConfig& ppo = cfg.ppo;
  // every stage's colons load before any work starts
  std::vector<std::vector<std::shared_ptr<const geometry::ColonModel>>> stage_colons;
  for (const auto& st : cfg.stages) stage_colons.push_back(StageColons(st));

  const fs::path out(opt.out_dir), ckpt_dir = out / "checkpoints";
  const std::string latest = (out / "latest.txt").string(), curve_path = (out / "learning_curve.csv").string();
  std::error_code ec;
  fs::create_directories(ckpt_dir, ec);
  if (ec || access(opt.out_dir.c_str(), W_OK) != 0)
    throw Error("--out " + opt.out_dir + ": cannot create or write the folder (" +
                (ec ? ec.message() : std::string(std::strerror(errno))) + "); choose a writable place");
  if (!opt.resume && fs::exists(latest))
    throw Error("--out " + opt.out_dir + ": it already holds a run; continue it with --resume or choose another folder");

  nn::Net net(cfg.net, ppo.learner_threads);
  Learner learner(&net, ppo);
  State state;
  std::mt19937_64 learn_rng(ppo.seed * 7 + 3);
  {
    std::mt19937_64 collect_rng(ppo.seed * 13 + 5);
    std::ostringstream a, b;
    a << collect_rng;
    b << learn_rng;
    state.collect_rng = a.str();
    state.learn_rng = b.str();
  }
  // the config as given; a --seed is said on top, as it wins over ppo.seed
  std::string config_text = cfg.yaml;
  if (opt.seed_override >= 0)
    config_text = "# run seed " + std::to_string(opt.seed_override) + " (--seed; it overrides ppo.seed below)\n" +
                  config_text;
  if (opt.resume && !opt.from_checkpoint.empty())
    throw Error("--from starts a new run from another run's checkpoint; --resume continues this one: use one");
  if (opt.resume || !opt.from_checkpoint.empty()) {
    // --resume: this run's newest checkpoint; --from: the one named, of another run
    fs::path ckpt;
    if (opt.resume) {
      if (!fs::exists(latest))
        throw Error("--resume: " + opt.out_dir + " has no checkpoint yet (latest.txt); start it without --resume");
      ckpt = ckpt_dir / (ReadRunFile(latest) + ".ckpt");
    } else {
      ckpt = fs::path(opt.from_checkpoint).replace_extension(".ckpt");
      if (!fs::exists(ckpt))
        throw Error("--from " + opt.from_checkpoint + ": no checkpoint " + ckpt.string() +
                    " (name one in another run's checkpoints/ folder)");
    }
    const fs::path json = fs::path(ckpt).replace_extension(".json");
    try {
      state = FromJson(nlohmann::json::parse(ReadRunFile(json.string())));
    } catch (const nlohmann::json::exception& e) {
      throw Error("trainer state " + json.string() + " is corrupt (" + e.what() +
                  (opt.resume ? "); delete latest.txt to restart the run" : "); choose another checkpoint"));
    }
    nn::LoadCheckpoint(ckpt.string(), &net, &learner.adam());
    std::istringstream(state.learn_rng) >> learn_rng;
    const std::string name = ckpt.stem().string();
    // the curve so far: this run's, or (--from) the other run's
    const fs::path curve_src =
        opt.resume ? fs::path(curve_path) : ckpt.parent_path().parent_path() / "learning_curve.csv";
    const std::string old_curve = fs::exists(curve_src) ? ReadRunFile(curve_src.string()) : std::string();
    if (!opt.resume) {  // the new run starts with a copy of the checkpoint
      CopyRunFile(ckpt, ckpt_dir / ckpt.filename());
      CopyRunFile(json, ckpt_dir / json.filename());
      WriteFileAtomic((out / "config.yaml").string(),
                      "# continued from " + fs::absolute(ckpt).string() + "\n" + config_text);
      WriteFileAtomic(latest, name);
    }
    // the curve keeps the rows the checkpoint had seen
    std::istringstream curve(old_curve);
    std::string kept = kCurveHeader, line;
    std::getline(curve, line);
    for (int64_t r = 0; r < state.curve_rows && std::getline(curve, line); ++r) kept += line + "\n";
    WriteFileAtomic(curve_path, kept);
    std::fprintf(stderr, "[train] %s %s at %lld steps (stage %d)\n", opt.resume ? "resumed" : "continued from",
                 opt.resume ? name.c_str() : ckpt.c_str(), static_cast<long long>(state.steps), state.stage);
  } else {
    net.InitParams(ppo.seed);
    WriteFileAtomic((out / "config.yaml").string(), config_text);
    WriteFileAtomic(curve_path, kCurveHeader);
  }

  int64_t total = 0;
  for (const auto& st : cfg.stages) total += st.steps;
  if (opt.max_steps > 0) total = std::min(total, opt.max_steps);

  RolloutBuffer buf;
  const int frame = cfg.env.image_size * cfg.env.image_size * 3;
  buf.Allocate(ppo.num_envs, ppo.time_horizon, ppo.sequence_length, net.shape().num_branches, net.shape().lstm, frame);
  std::ofstream curve(curve_path, std::ios::app);
  const auto t_start = Clock::now();
  const int64_t steps_at_start = state.steps;
  StatusLine status(/*tty_every_s=*/1.0, /*log_every_s=*/30.0);
  bool stop_said = false;  // the user was told a stop waits for the checkpoint

  auto save_checkpoint = [&](bool final) {
    char name[64];
    std::snprintf(name, sizeof name, "step_%010lld", static_cast<long long>(state.steps));
    const std::string previous = fs::exists(latest) ? ReadRunFile(latest) : "";
    const int64_t previous_steps = previous.empty() ? 0 : StepsOf(previous, latest);
    const int64_t k = ppo.keep_checkpoint_every_steps, kept_before = state.kept_steps;
    if (k > 0 && state.steps / k > previous_steps / k) state.kept_steps = state.steps;
    const std::string ckpt = (ckpt_dir / (std::string(name) + ".ckpt")).string();
    nn::SaveCheckpoint(ckpt, net, &learner.adam());
    std::ostringstream lr;
    lr << learn_rng;
    state.learn_rng = lr.str();
    WriteFileAtomic((ckpt_dir / (std::string(name) + ".json")).string(), ToJson(state).dump(1) + "\n");
    WriteFileAtomic(latest, name);  // the checkpoint exists only once this names it
    // the previous one goes, unless it was the first past a multiple of
    // keep_checkpoint_every_steps (a point to branch a curriculum from)
    if (!previous.empty() && previous != name && previous_steps != kept_before) {
      fs::remove(ckpt_dir / (previous + ".ckpt"), ec);
      fs::remove(ckpt_dir / (previous + ".json"), ec);
    }
    if (final) nn::SaveCheckpoint((out / "policy.ckpt").string(), net, nullptr);
    if (on_checkpoint) on_checkpoint(opt.out_dir);
  };

  for (; state.stage < static_cast<int>(cfg.stages.size()) && state.steps < total; ++state.stage, state.stage_steps = 0) {
    const Stage& st = cfg.stages[state.stage];
    while (state.stage_steps < st.steps && state.steps < total) {
      // one segment: fresh episodes from here to the next checkpoint
      env::VecEnv envs(stage_colons[state.stage], cfg.env, ppo.num_envs, ppo.env_threads,
                       env::EpisodeSeed(ppo.seed, 7919 + state.stage, state.segment));
      RolloutCollector collector(&envs, &net, 0);
      collector.set_rng_state(state.collect_rng);
      collector.Restart();
      const int64_t segment_start = state.steps;
      const int64_t segment_end = std::min({state.steps + ppo.checkpoint_every_steps,
                                            state.steps + (st.steps - state.stage_steps), total});
      CurveRow row;
      std::vector<EpisodeStat> window;
      int row_iterations = 0;
      double env_s = 0, infer_s = 0, learn_s = 0;
      while (state.steps < segment_end) {
        const auto t0 = Clock::now();
        collector.Collect(&buf);
        const auto t1 = Clock::now();
        ComputeGae(ppo.gamma, ppo.gae_lambda, &buf);
        const UpdateStats us = learner.Update(buf, double(state.steps) / total, learn_rng);
        const auto t2 = Clock::now();
        state.steps += buf.samples();
        state.stage_steps += buf.samples();
        ++state.iteration;
        env_s += std::chrono::duration<double>(t1 - t0).count();
        learn_s += std::chrono::duration<double>(t2 - t1).count();
        for (auto& e : collector.TakeFinished()) window.push_back(e);
        row.policy_loss += us.loss.policy, row.value_loss += us.loss.value, row.entropy += us.loss.entropy;
        row.approx_kl += us.loss.approx_kl, row.clip_fraction += us.loss.clip_fraction, row.grad_norm += us.grad_norm;
        row.learning_rate = us.learning_rate;
        if (++row_iterations < opt.rows_every_iterations && state.steps < segment_end) continue;

        // one curve row per window of iterations
        const double k = 1.0 / row_iterations;
        row.policy_loss *= k, row.value_loss *= k, row.entropy *= k, row.approx_kl *= k;
        row.clip_fraction *= k, row.grad_norm *= k;
        row.steps = state.steps;
        row.stage = state.stage;
        state.episodes += static_cast<int64_t>(window.size());
        row.episodes = state.episodes;
        double rn = 0, sc = 0, len = 0, pr = 0, back = 0, fail = 0, perf = 0;
        for (const auto& e : window) {
          rn += std::clamp(e.episode_return / std::max(1, e.length), -1.0, 1.0);
          sc += e.success, len += e.length, pr += e.progress, perf += e.perforations;
          back += e.end == env::EndReason::kBackAtStart;
          fail += e.end == env::EndReason::kFailure;
        }
        const double n = static_cast<double>(window.size());
        row.reward_norm = n ? rn / n : NAN;
        row.success = n ? sc / n : NAN;
        row.episode_length = n ? len / n : NAN;
        row.progress = n ? pr / n : NAN;
        row.back_at_start = n ? back / n : NAN;
        row.failure = n ? fail / n : NAN;
        row.perforations = n ? perf / n : NAN;
        infer_s = collector.infer_seconds();
        row.infer_s = infer_s;
        row.env_s = env_s - infer_s;
        row.learn_s = learn_s;
        row.steps_per_s = (row_iterations * buf.samples()) / std::max(1e-9, env_s + learn_s);
        curve << CurveLine(row) << std::flush;
        if (!curve)
          throw Error("cannot write " + curve_path + ": " + OsReason(errno) + ", then continue with --resume");
        ++state.curve_rows;

        if (stop && stop->load() && !stop_said) {  // the checkpoint is a segment's end
          stop_said = true;
          std::fprintf(stderr,
                       "\n[train] stopping at the next checkpoint, step %lld; Ctrl-C again quits at "
                       "once (back to step %lld on --resume)\n",
                       static_cast<long long>(segment_end), static_cast<long long>(segment_start));
        }
        const double el = std::chrono::duration<double>(Clock::now() - t_start).count();
        if (status.Due(el)) {
          const double rate = (state.steps - steps_at_start) / std::max(el, 1e-9);
          char line[512];
          std::snprintf(line, sizeof line,
                        "[train %s %d/%zu] steps %lld/%lld  %.0f steps/s  reward %.3f  success %.2f  "
                        "episodes %lld  ETA %s",
                        st.name.c_str(), state.stage + 1, cfg.stages.size(), static_cast<long long>(state.steps),
                        static_cast<long long>(total), rate, row.reward_norm, row.success,
                        static_cast<long long>(state.episodes),
                        FormatEta((total - state.steps) / std::max(rate, 1e-9)).c_str());
          status.Print(el, line);
        }
        row = CurveRow();
        window.clear();
        row_iterations = 0;
        env_s = learn_s = 0;
        collector.reset_infer_seconds();
      }
      state.collect_rng = collector.rng_state();
      ++state.segment;
      save_checkpoint(state.steps >= total);
      if (stop && stop->load()) {
        std::fprintf(stderr, "\n[train] stopped at %lld steps; continue with --resume\n",
                     static_cast<long long>(state.steps));
        return;
      }
    }
  }
  status.Finish();
  if (!fs::exists(out / "policy.ckpt")) save_checkpoint(true);
}

}  // namespace colonsim::rl
