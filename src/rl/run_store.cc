#include "colonsim/rl/run_store.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "colonsim/common/csv.h"
#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"
#include "colonsim/nn/checkpoint.h"

namespace colonsim::rl {
namespace fs = std::filesystem;
namespace {

constexpr char kLatest[] = "latest.txt";
constexpr char kCurve[] = "learning_curve.csv";
constexpr char kCheckpoints[] = "checkpoints";

constexpr char kCurveHeader[] =
    "steps,stage,episodes,reward_norm,success,episode_length,progress,back_at_start,failure,perforations,"
    "policy_loss,value_loss,entropy,"
    "approx_kl,clip_fraction,grad_norm,learning_rate,steps_per_s,env_s,infer_s,learn_s,teacher_loss\n";

std::string CurveLine(const CurveRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld,%d,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.1f,%.3f,%.3f,%.3f,%.6g\n",
                static_cast<long long>(r.steps), r.stage, static_cast<long long>(r.episodes), r.reward_norm,
                r.success, r.episode_length, r.progress, r.back_at_start, r.failure, r.perforations, r.policy_loss,
                r.value_loss, r.entropy, r.approx_kl, r.clip_fraction, r.grad_norm, r.learning_rate, r.steps_per_s,
                r.env_s, r.infer_s, r.learn_s, r.teacher_loss);
  return buf;
}

nlohmann::json ToJson(const TrainerState& s) {
  nlohmann::json j = {{"stage", s.stage},           {"steps", s.steps},     {"stage_steps", s.stage_steps},
                      {"iteration", s.iteration},   {"episodes", s.episodes}, {"segment", s.segment},
                      {"curve_rows", s.curve_rows}, {"kept_steps", s.kept_steps}, {"collect_rng", s.collect_rng},
                      {"learn_rng", s.learn_rng}};
  if (s.ranks > 1) j["ranks"] = s.ranks, j["rank_collect_rngs"] = s.rank_collect_rngs;
  return j;
}

TrainerState FromJson(const nlohmann::json& j) {
  TrainerState s;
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
  s.ranks = j.value("ranks", 1);  // optional: a single process's state has neither
  s.rank_collect_rngs = j.value("rank_collect_rngs", std::vector<std::string>());
  if (s.ranks < 1 || s.rank_collect_rngs.size() != static_cast<size_t>(s.ranks - 1))
    throw nlohmann::json::other_error::create(501, "'ranks' and 'rank_collect_rngs' disagree", &j);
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

// the name of the checkpoint taken after `steps` env steps (latest.txt holds it)
std::string CheckpointName(int64_t steps) {
  char name[64];
  std::snprintf(name, sizeof name, "step_%010lld", static_cast<long long>(steps));
  return name;
}

// a copy of `from` at `to`, replacing it; Error naming both on failure
void CopyRunFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec)
    throw Error("cannot copy " + from.string() + " to " + to.string() + ": " + ec.message() +
                "; hint: check that the folder is writable and the disk not full");
}

}  // namespace

std::string TrainerStateText(const TrainerState& state) { return ToJson(state).dump(1) + "\n"; }

TrainerState ParseTrainerState(const std::string& text) { return FromJson(nlohmann::json::parse(text)); }

std::vector<CurveRow> ReadCurve(const std::string& path) {
  const CsvFile f = CsvFile::Read(path, "learning curve", "expected the learning_curve.csv of a colonsim train run");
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
    r.teacher_loss = get("teacher_loss");
  }
  return rows;
}

bool RunStore::HoldsRun(const std::string& dir) { return fs::exists(fs::path(dir) / kLatest); }

RunStore::RunStore(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / kCheckpoints, ec);
  if (ec || access(dir_.c_str(), W_OK) != 0)
    throw Error("run folder " + dir_ + ": cannot create or write it (" +
                (ec ? ec.message() : std::string(std::strerror(errno))) + "); hint: choose a writable place");
}

std::string RunStore::Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

std::string RunStore::CheckpointPath(const std::string& name) const {
  return (fs::path(dir_) / kCheckpoints / name).string();
}

std::string RunStore::LatestName() const { return HoldsRun(dir_) ? ReadRunFile(Path(kLatest)) : std::string(); }

bool RunStore::HasPolicy() const { return fs::exists(Path("policy.ckpt")); }

void RunStore::CheckHoldsNoRun() const {
  if (HoldsRun(dir_))
    throw Error("run folder " + dir_ + " already holds a run (" + Path(kLatest) +
                "); hint: resume it, or choose another folder");
}

void RunStore::StartNew(const std::string& config_text) {
  CheckHoldsNoRun();
  WriteFileAtomic(Path("config.yaml"), config_text);
  WriteFileAtomic(Path(kCurve), kCurveHeader);
}

RunStart RunStore::Load(const std::string& ckpt, const std::string& corrupt_hint, nn::Net* net,
                        nn::Adam* adam) const {
  const std::string json = fs::path(ckpt).replace_extension(".json").string();
  RunStart start;
  start.checkpoint = ckpt;
  try {
    start.state = FromJson(nlohmann::json::parse(ReadRunFile(json)));
  } catch (const nlohmann::json::exception& e) {
    throw Error("trainer state " + json + " is corrupt (" + e.what() + "); hint: " + corrupt_hint);
  }
  nn::LoadCheckpoint(ckpt, net, adam);
  return start;
}

RunStart RunStore::Resume(nn::Net* net, nn::Adam* adam) {
  if (!HoldsRun(dir_))
    throw Error("run folder " + dir_ + " has no checkpoint to resume (no " + Path(kLatest) +
                "); hint: start the run anew");
  const RunStart start = Load(CheckpointPath(LatestName() + ".ckpt"), "delete " + Path(kLatest) +
                              " to restart the run", net, adam);
  KeepCurveRows(Path(kCurve), start.state.curve_rows);
  return start;
}

RunStart RunStore::Branch(const std::string& checkpoint, const std::string& config_text, nn::Net* net,
                          nn::Adam* adam) {
  CheckHoldsNoRun();
  const fs::path ckpt = fs::path(checkpoint).replace_extension(".ckpt");
  if (!fs::exists(ckpt))
    throw Error("checkpoint " + ckpt.string() +
                " does not exist; hint: name a step_N.ckpt in another run's checkpoints/ folder");
  const RunStart start = Load(ckpt.string(), "choose another checkpoint", net, adam);
  const fs::path json = fs::path(ckpt).replace_extension(".json");
  const std::string name = CheckpointName(start.state.steps);
  CopyRunFile(ckpt, CheckpointPath(name + ".ckpt"));
  CopyRunFile(json, CheckpointPath(name + ".json"));
  WriteFileAtomic(Path("config.yaml"), "# continued from " + fs::absolute(ckpt).string() + "\n" + config_text);
  WriteFileAtomic(Path(kLatest), name);
  // a run's checkpoint has its curve in the run folder; a shipped policy
  // (assets/policies/NAME.ckpt) has it beside itself as NAME_learning_curve.csv
  const fs::path run_curve = ckpt.parent_path().parent_path() / kCurve;
  const fs::path own_curve = fs::path(ckpt).replace_filename(ckpt.stem().string() + "_" + kCurve);
  KeepCurveRows((fs::exists(run_curve) ? run_curve : own_curve).string(), start.state.curve_rows);
  return start;
}

void RunStore::KeepCurveRows(const std::string& source, int64_t rows) {
  std::istringstream curve(fs::exists(source) ? ReadRunFile(source) : std::string());
  std::string kept = kCurveHeader, line;
  std::getline(curve, line);  // the source's header
  // a row written before a column was added gets NaN for it
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  const auto columns = fields(kCurveHeader);
  for (int64_t r = 0; r < rows && std::getline(curve, line); ++r) {
    for (auto f = fields(line); f < columns; ++f) line += ",nan";
    kept += line + "\n";
  }
  WriteFileAtomic(Path(kCurve), kept);
}

void RunStore::SaveCheckpoint(const nn::Net& net, nn::Adam* adam, int64_t keep_every_steps, bool final,
                              TrainerState* state) {
  const std::string name = CheckpointName(state->steps), latest = Path(kLatest);
  const std::string previous = LatestName();
  const int64_t previous_steps = previous.empty() ? 0 : StepsOf(previous, latest);
  const int64_t k = keep_every_steps, kept_before = state->kept_steps;
  if (k > 0 && state->steps / k > previous_steps / k) state->kept_steps = state->steps;
  nn::SaveCheckpoint(CheckpointPath(name + ".ckpt"), net, adam);
  WriteFileAtomic(CheckpointPath(name + ".json"), TrainerStateText(*state));
  WriteFileAtomic(latest, name);  // the checkpoint exists only once this names it
  if (!previous.empty() && previous != name && previous_steps != kept_before) {
    std::error_code ec;  // a leftover old checkpoint does no harm
    fs::remove(CheckpointPath(previous + ".ckpt"), ec);
    fs::remove(CheckpointPath(previous + ".json"), ec);
  }
  if (final) nn::SaveCheckpoint(Path("policy.ckpt"), net, nullptr);
}

void RunStore::AppendCurveRow(const CurveRow& row) {
  if (!curve_.is_open()) curve_.open(Path(kCurve), std::ios::app);
  curve_ << CurveLine(row) << std::flush;
  if (!curve_)
    throw Error("cannot write " + Path(kCurve) + ": " + OsReason(errno) + ", then resume the run");
}

}  // namespace colonsim::rl
