#include "colonsim/rl/trainer.h"

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <iterator>
#include <sstream>
#include <type_traits>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/common/thread_pool.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/rl/collective.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/nn/checkpoint.h"
#include "colonsim/rl/learner.h"
#include "colonsim/rl/rollout.h"
#include "train_progress.h"

namespace colonsim::rl {
namespace {
using Clock = std::chrono::steady_clock;
using Colons = std::vector<std::shared_ptr<const geometry::ColonModel>>;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string RngText(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

// one of a stage's colons: a named one (C0..C3 or a mesh file), else its
// generated ones in seed order
std::shared_ptr<const geometry::ColonModel> StageColon(const Stage& st, int k) {
  if (k < static_cast<int>(st.colons.size())) {
    const std::string& c = st.colons[k];
    try {
      return std::make_shared<const geometry::ColonModel>(geometry::LoadNamedColon(c));
    } catch (const Error& e) {
      throw Error("stage '" + st.name + "': colon " + c + ": " + e.what());
    }
  }
  const int g = k - static_cast<int>(st.colons.size());
  if (st.family == "realistic") {
    geometry::RealisticParams p;
    p.seed = st.generated_seed0 + g;
    return std::make_shared<const geometry::ColonModel>(
        geometry::GenerateRealisticColon(p, "gen:realistic:" + std::to_string(p.seed)));
  }
  geometry::GeneratorParams p;
  p.seed = st.generated_seed0 + g;
  p.complexity = st.generated <= 1 ? st.complexity_lo
                                   : st.complexity_lo + (st.complexity_hi - st.complexity_lo) * g / (st.generated - 1);
  return std::make_shared<const geometry::ColonModel>(geometry::GenerateColon(p, "gen" + std::to_string(p.seed)));
}

// a stage's colons, made on every thread of the pool (a realistic colon
// takes seconds), with a line of progress per tenth when there are many
Colons StageColons(const Stage& st, ThreadPool& pool) {
  const int n = static_cast<int>(st.colons.size()) + st.generated;
  Colons out(n);
  TaskCounter work;
  std::atomic<int> made{0};
  const auto t0 = std::chrono::steady_clock::now();
  pool.RunOnEach([&](int) {
    for (uint32_t k = work.Claim(); k < static_cast<uint32_t>(n); k = work.Claim()) {
      out[k] = StageColon(st, static_cast<int>(k));
      const int done = ++made;
      if (n >= 10 && done % (n / 10) == 0)
        std::fprintf(stderr, "[train] stage '%s': %d of %d colons made, %.0f s\n", st.name.c_str(), done, n,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  });
  return out;
}

// ----------------------------- data-parallel ranks -----------------------------

// streams of EpisodeSeed for ranks past 0 (rank 0 keeps a single process's)
constexpr int kRankEnvStream = 104729, kRankCollectStream = 104723;

// rank `rank` of `size`'s colons of a stage: round robin when there are
// several, so each colon is some rank's; a rank past the count takes one
Colons RankShare(const Colons& all, int rank, int size) {
  if (size == 1 || all.size() <= 1) return all;
  Colons mine;
  for (size_t i = rank; i < all.size(); i += size) mine.push_back(all[i]);
  if (mine.empty()) mine.push_back(all[rank % all.size()]);
  return mine;
}

// the seed of a segment's envs on `rank`: rank 0's is a single process's
uint64_t RankEnvSeed(uint64_t run_seed, int stage, int64_t segment, int rank) {
  const uint64_t seed = env::EpisodeSeed(run_seed, 7919 + stage, segment);
  return rank == 0 ? seed : env::EpisodeSeed(seed, kRankEnvStream, rank);
}

// the collector RNG a run starts with on `rank`
std::string StartCollectRng(uint64_t run_seed, int rank) {
  const uint64_t seed = rank == 0 ? run_seed * 13 + 5 : env::EpisodeSeed(run_seed, kRankCollectStream, rank);
  return RngText(std::mt19937_64(seed));
}

// a test's stand-in for a rank that dies: COLONSIM_TEST_RANK_EXIT=R:S kills
// rank R (SIGKILL) at its first checkpoint at or past S env steps
void MaybeDieForTest(const Collective& ranks, int64_t steps) {
  const char* spec = std::getenv("COLONSIM_TEST_RANK_EXIT");
  int rank = -1;
  long long at = 0;
  if (!spec || std::sscanf(spec, "%d:%lld", &rank, &at) != 2) return;
  if (rank == ranks.rank() && steps >= at) raise(SIGKILL);
}

// what a rank's episodes are, as bytes for a gather
static_assert(std::is_trivially_copyable_v<EpisodeStat>);
std::string EpisodeBytes(const std::vector<EpisodeStat>& e) {
  return std::string(reinterpret_cast<const char*>(e.data()), e.size() * sizeof(EpisodeStat));
}
void AppendEpisodes(const std::string& bytes, std::vector<EpisodeStat>* out) {
  const size_t n = bytes.size() / sizeof(EpisodeStat), old = out->size();
  out->resize(old + n);
  std::memcpy(out->data() + old, bytes.data(), n * sizeof(EpisodeStat));
}

// ------------------------------ PPO iteration --------------------------------

// what one iteration saw, for the learning curve
struct IterationStats {
  UpdateStats update;
  std::vector<EpisodeStat> episodes;  // ended during the rollout
  int samples = 0;                    // env steps taken
  double env_s = 0, learn_s = 0;      // wall clock: the rollout (env and inference), the update
  double allreduce_s = 0;             // of learn_s: averaging gradients over the ranks
};

// one PPO iteration, read top to bottom as CleanRL's loop: a rollout of
// every env with the current policy, GAE advantages, epochs of minibatch
// updates (schedules at `progress` of the run), and what it saw
IterationStats PpoIteration(const PpoConfig& ppo, double progress, RolloutCollector* collector,
                            Learner* learner, RolloutBuffer* buffer, std::mt19937_64& learn_rng) {
  IterationStats it;
  const auto t0 = Clock::now();
  collector->Collect(buffer);
  const auto t1 = Clock::now();
  ComputeGae(ppo.gamma, ppo.gae_lambda, buffer);
  it.update = learner->Update(*buffer, progress, learn_rng);
  const auto t2 = Clock::now();
  it.episodes = collector->TakeFinished();
  it.samples = buffer->samples();
  it.env_s = Seconds(t1 - t0);
  it.learn_s = Seconds(t2 - t1);
  it.allreduce_s = it.update.allreduce_s;
  return it;
}

// ------------------------------- curve rows ----------------------------------

// the iterations of one learning-curve row: losses summed, episodes kept
class CurveWindow {
 public:
  void Add(const IterationStats& it) {
    const LossStats& l = it.update.loss;
    sum_.policy_loss += l.policy, sum_.value_loss += l.value, sum_.entropy += l.entropy;
    sum_.approx_kl += l.approx_kl, sum_.clip_fraction += l.clip_fraction, sum_.grad_norm += it.update.grad_norm;
    sum_.teacher_loss += l.teacher;
    sum_.learning_rate = it.update.learning_rate;
    episodes_.insert(episodes_.end(), it.episodes.begin(), it.episodes.end());
    samples_ += it.samples;
    env_s_ += it.env_s, learn_s_ += it.learn_s, allreduce_s_ += it.allreduce_s;
    ++iterations_;
  }
  int iterations() const { return iterations_; }
  int64_t num_episodes() const { return num_episodes_ >= 0 ? num_episodes_ : static_cast<int64_t>(episodes_.size()); }
  double allreduce_s() const { return allreduce_s_; }

  // the window of every rank of a job (all call it): losses and times the
  // means over the ranks, samples and episode counts their sums, and on
  // rank 0 every rank's episodes in rank order; `infer_s` likewise
  void CombineRanks(const Collective& ranks, double* infer_s) {
    if (!ranks.distributed()) return;
    CurveRow& r = sum_;
    double v[] = {r.policy_loss, r.value_loss, r.entropy, r.approx_kl, r.clip_fraction, r.grad_norm,
                  env_s_, learn_s_, allreduce_s_, *infer_s, static_cast<double>(samples_),
                  static_cast<double>(episodes_.size()), r.teacher_loss};
    ranks.AllreduceSum(v, std::size(v));
    const double k = 1.0 / ranks.size();
    r.policy_loss = v[0] * k, r.value_loss = v[1] * k, r.entropy = v[2] * k, r.approx_kl = v[3] * k;
    r.clip_fraction = v[4] * k, r.grad_norm = v[5] * k;
    env_s_ = v[6] * k, learn_s_ = v[7] * k, allreduce_s_ = v[8] * k, *infer_s = v[9] * k;
    samples_ = static_cast<int64_t>(v[10]);
    num_episodes_ = static_cast<int64_t>(v[11]);
    r.teacher_loss = v[12] * k;
    const std::vector<std::string> all = ranks.GatherToRoot(EpisodeBytes(episodes_));
    if (ranks.rank() != 0) return;
    episodes_.clear();
    for (const auto& bytes : all) AppendEpisodes(bytes, &episodes_);
  }

  // the row: loss means over the iterations, episode means over the
  // episodes (NaN when none ended); `infer_s` of the window's env time is
  // the policy's
  CurveRow Row(int64_t steps, int stage, int64_t episodes_so_far, double infer_s) const {
    CurveRow r = sum_;
    const double k = 1.0 / iterations_;
    r.policy_loss *= k, r.value_loss *= k, r.entropy *= k, r.approx_kl *= k;
    r.clip_fraction *= k, r.grad_norm *= k, r.teacher_loss *= k;
    r.steps = steps;
    r.stage = stage;
    r.episodes = episodes_so_far;
    double rn = 0, sc = 0, len = 0, pr = 0, back = 0, fail = 0, perf = 0;
    for (const auto& e : episodes_) {
      rn += std::clamp(e.episode_return / std::max(1, e.length), -1.0, 1.0);
      sc += e.success, len += e.length, pr += e.progress, perf += e.perforations;
      back += e.end == env::EndReason::kBackAtStart;
      fail += e.end == env::EndReason::kFailure;
    }
    const double n = static_cast<double>(episodes_.size());
    r.reward_norm = n ? rn / n : NAN;
    r.success = n ? sc / n : NAN;
    r.episode_length = n ? len / n : NAN;
    r.progress = n ? pr / n : NAN;
    r.back_at_start = n ? back / n : NAN;
    r.failure = n ? fail / n : NAN;
    r.perforations = n ? perf / n : NAN;
    r.infer_s = infer_s;
    r.env_s = env_s_ - infer_s;
    r.learn_s = learn_s_;
    r.steps_per_s = samples_ / std::max(1e-9, env_s_ + learn_s_);
    return r;
  }

 private:
  CurveRow sum_;
  std::vector<EpisodeStat> episodes_;
  int iterations_ = 0;
  int64_t samples_ = 0;
  int64_t num_episodes_ = -1;  // all ranks' once combined
  double env_s_ = 0, learn_s_ = 0, allreduce_s_ = 0;
};

// --------------------------------- trainer -----------------------------------

class Trainer {
 public:
  Trainer(const TrainConfig& config, const TrainOptions& options, const std::atomic<bool>* stop,
          const std::function<void(const std::string&)>& on_checkpoint);
  TrainSummary Run();

 private:
  // the network, Adam, counters and RNGs: fresh, or from a checkpoint
  void Start();
  // one segment: fresh episodes from the state's step up to the next
  // checkpoint, the stage's end or the run's, whichever comes first
  void RunSegment(const Stage& stage, TrainProgress* progress);
  // the curve row of `window`; the status line
  void WriteRow(const CurveWindow& window, double infer_s, const Stage& stage, TrainProgress* progress);
  void Checkpoint(bool final);
  // rank 0's network, Adam and state on every rank, each rank's collector
  // RNG picked from the state (a data-parallel job; nothing for one process)
  void ShareStart(bool fresh);
  // a new run's weights: random from the run seed, or ppo.init_policy's
  void InitWeights();
  // every rank's collector RNG into rank 0's state_, for its checkpoint
  void GatherCollectRngs();
  // fails on rank 0, naming the ranks, unless all hold the same parameters
  void CheckSameParams() const;
  bool StopRequested() const { return stop_ && stop_->load(); }
  bool root() const { return ranks_.rank() == 0; }
  TrainSummary Summary(bool stopped) const;

  const TrainConfig& cfg_;
  const TrainOptions& opt_;
  const std::atomic<bool>* stop_;
  const std::function<void(const std::string&)>& on_checkpoint_;
  const Collective& ranks_;
  ThreadPool pool_;  // makes the colons, steps the envs, runs the net and Adam
  std::vector<Colons> stage_colons_;  // this rank's share
  int64_t total_ = 0;  // env steps the run ends at (all ranks')
  std::unique_ptr<RunStore> store_;  // rank 0's alone
  nn::Net net_;
  Learner learner_;
  RolloutBuffer buffer_;
  std::mt19937_64 learn_rng_;
  TrainerState state_;
  int64_t updates_ = 0;                 // PPO updates this process ran
  double learn_s_ = 0, allreduce_s_ = 0;  // their wall clock, and its gradient averaging
};

Trainer::Trainer(const TrainConfig& config, const TrainOptions& options, const std::atomic<bool>* stop,
                 const std::function<void(const std::string&)>& on_checkpoint)
    : cfg_(config),
      opt_(options),
      stop_(stop),
      on_checkpoint_(on_checkpoint),
      ranks_(Collective::World()),
      pool_(config.ppo.threads),
      stage_colons_([&] {  // every stage's colons load before any work starts
        std::vector<Colons> all;
        for (const auto& st : config.stages)
          all.push_back(RankShare(StageColons(st, pool_), ranks_.rank(), ranks_.size()));
        return all;
      }()),
      store_(ranks_.rank() == 0 ? std::make_unique<RunStore>(options.out_dir) : nullptr),
      net_(config.net, pool_),
      learner_(&net_, config.ppo, &ranks_) {
  for (const auto& st : cfg_.stages) total_ += st.steps;
  if (opt_.max_steps > 0) total_ = std::min(total_, opt_.max_steps);
  const PpoConfig& ppo = cfg_.ppo;
  buffer_.Allocate(ppo.num_envs, ppo.time_horizon, ppo.sequence_length, net_.shape().num_branches,
                   net_.shape().lstm, cfg_.env.image_size * cfg_.env.image_size * 3);
  Start();
}

void Trainer::Start() {
  const uint64_t seed = cfg_.ppo.seed;
  learn_rng_.seed(seed * 7 + 3);
  state_.collect_rng = StartCollectRng(seed, 0);
  state_.learn_rng = RngText(learn_rng_);
  // the config as given; a run seed is said on top, as it wins over ppo.seed
  std::string config_text = cfg_.yaml;
  if (opt_.seed_override >= 0)
    config_text = "# run seed " + std::to_string(opt_.seed_override) + " (it overrides ppo.seed below)\n" + config_text;
  const bool fresh = !opt_.resume && opt_.from_checkpoint.empty();
  if (fresh) {
    InitWeights();
    if (root()) store_->StartNew(config_text);
  } else if (root()) {
    const RunStart start = opt_.resume ? store_->Resume(&net_, &learner_.adam())
                                       : store_->Branch(opt_.from_checkpoint, config_text, &net_, &learner_.adam());
    if (opt_.resume && start.state.ranks != ranks_.size())
      throw Error("checkpoint " + start.checkpoint + " comes from a job of " + std::to_string(start.state.ranks) +
                  " rank(s), this one has " + std::to_string(ranks_.size()) + "; hint: resume it with mpirun -np " +
                  std::to_string(start.state.ranks) + (start.state.ranks == 1 ? " or without mpirun" : ""));
    state_ = start.state;
    TrainProgress::Started(start, opt_.resume);
  }
  ShareStart(fresh);
  std::istringstream(state_.learn_rng) >> learn_rng_;
}

void Trainer::InitWeights() {
  const std::string& policy = cfg_.ppo.init_policy;
  if (policy.empty()) return net_.InitParams(cfg_.ppo.seed);
  nn::LoadCheckpoint(policy, &net_, nullptr);
  if (root()) std::fprintf(stderr, "[train] new run from the weights of %s\n", policy.c_str());
}

void Trainer::ShareStart(bool fresh) {
  if (!ranks_.distributed()) return;
  ranks_.BroadcastFromRoot(net_.params(), net_.buffer_size());
  nn::Adam& adam = learner_.adam();
  ranks_.BroadcastFromRoot(adam.m(), adam.size());
  ranks_.BroadcastFromRoot(adam.v(), adam.size());
  adam.set_step(std::stoll(ranks_.BroadcastFromRoot(std::to_string(adam.step()))));
  state_ = ParseTrainerState(ranks_.BroadcastFromRoot(TrainerStateText(state_)));
  const int r = ranks_.rank();
  // a fresh run, or a branch from a checkpoint of fewer ranks: fresh RNGs
  const bool stored = !fresh && r < state_.ranks;
  if (r > 0) state_.collect_rng = stored ? state_.rank_collect_rngs[r - 1] : StartCollectRng(cfg_.ppo.seed, r);
  state_.ranks = ranks_.size();
}

void Trainer::GatherCollectRngs() {
  state_.ranks = ranks_.size();
  state_.rank_collect_rngs.clear();
  if (!ranks_.distributed()) return;
  std::vector<std::string> all = ranks_.GatherToRoot(state_.collect_rng);
  if (root()) state_.rank_collect_rngs.assign(all.begin() + 1, all.end());
}

void Trainer::CheckSameParams() const {
  if (!ranks_.distributed()) return;
  const uint64_t mine = Fnv1a(net_.params(), net_.buffer_size() * sizeof(float));
  const std::vector<std::string> all = ranks_.GatherToRoot(std::to_string(mine));
  for (size_t r = 1; r < all.size(); ++r)
    if (all[r] != all[0])
      throw Error("at step " + std::to_string(state_.steps) + " rank " + std::to_string(r) +
                  "'s parameters differ from rank 0's (FNV-1a " + all[r] + " against " + all[0] +
                  "); the gradient allreduce gave the ranks different bits; the previous checkpoint is the "
                  "last good one");
}

TrainSummary Trainer::Run() {
  TrainProgress progress(total_, state_.steps, static_cast<int>(cfg_.stages.size()));
  for (; state_.stage < static_cast<int>(cfg_.stages.size()) && state_.steps < total_;
       ++state_.stage, state_.stage_steps = 0) {
    const Stage& stage = cfg_.stages[state_.stage];
    while (state_.stage_steps < stage.steps && state_.steps < total_) {
      RunSegment(stage, &progress);
      Checkpoint(/*final=*/state_.steps >= total_);
      if (ranks_.AnyTrue(StopRequested())) {  // every rank stops at the same checkpoint
        progress.Finish();
        return Summary(/*stopped=*/true);
      }
    }
  }
  progress.Finish();
  // a resumed run that had ended without it
  if (ranks_.AnyTrue(root() && !store_->HasPolicy())) Checkpoint(/*final=*/true);
  return Summary(/*stopped=*/false);
}

TrainSummary Trainer::Summary(bool stopped) const {
  TrainSummary s;
  s.steps = state_.steps;
  s.stopped = stopped;
  s.ranks = ranks_.size();
  s.params_hash = Fnv1a(net_.params(), net_.buffer_size() * sizeof(float));
  s.updates = updates_;
  s.learn_s = learn_s_;
  s.allreduce_s = allreduce_s_;
  return s;
}

void Trainer::RunSegment(const Stage& stage, TrainProgress* progress) {
  const PpoConfig& ppo = cfg_.ppo;
  env::VecEnv envs(stage_colons_[state_.stage], cfg_.env, ppo.num_envs, pool_,
                   RankEnvSeed(ppo.seed, state_.stage, state_.segment, ranks_.rank()));
  RolloutCollector collector(&envs, &net_, 0);
  const int64_t segment_start = state_.steps;
  const int64_t segment_end = std::min(
      {state_.steps + ppo.checkpoint_every_steps, state_.steps + (stage.steps - state_.stage_steps), total_});
  // the teacher only where the segment overlaps its window
  if (ppo.teacher_coef > 0 && ppo.teacher_from * total_ < segment_end && ppo.teacher_until * total_ > segment_start)
    collector.SetTeacher(cfg_.teacher, ppo.teacher_blind_only);
  collector.set_rng_state(state_.collect_rng);
  collector.Restart();
  CurveWindow window;
  while (state_.steps < segment_end) {
    const IterationStats it = PpoIteration(ppo, static_cast<double>(state_.steps) / total_, &collector,
                                           &learner_, &buffer_, learn_rng_);
    const int64_t samples = static_cast<int64_t>(it.samples) * ranks_.size();  // every rank's
    state_.steps += samples;
    state_.stage_steps += samples;
    ++state_.iteration;
    window.Add(it);
    ++updates_, learn_s_ += it.learn_s, allreduce_s_ += it.allreduce_s;
    if (window.iterations() < opt_.rows_every_iterations && state_.steps < segment_end) continue;
    if (StopRequested() && root()) progress->StopRequested(segment_end, segment_start);
    double infer_s = collector.infer_seconds();
    window.CombineRanks(ranks_, &infer_s);
    WriteRow(window, infer_s, stage, progress);
    window = CurveWindow();
    collector.reset_infer_seconds();
  }
  state_.collect_rng = collector.rng_state();
  ++state_.segment;
}

void Trainer::WriteRow(const CurveWindow& window, double infer_s, const Stage& stage, TrainProgress* progress) {
  state_.episodes += window.num_episodes();
  ++state_.curve_rows;
  if (!root()) return;
  const CurveRow row = window.Row(state_.steps, state_.stage, state_.episodes, infer_s);
  store_->AppendCurveRow(row);
  progress->Row(row, stage.name);
}

void Trainer::Checkpoint(bool final) {
  state_.learn_rng = RngText(learn_rng_);
  GatherCollectRngs();
  CheckSameParams();
  if (root()) {
    store_->SaveCheckpoint(net_, &learner_.adam(), cfg_.ppo.keep_checkpoint_every_steps, final, &state_);
    if (on_checkpoint_) on_checkpoint_(opt_.out_dir);
  }
  ranks_.Barrier();  // the checkpoint is whole before any rank goes on (or dies)
  MaybeDieForTest(ranks_, state_.steps);
}

// the checkpoint a run starts from (`what`: the flag or key that names it)
// is a readable policy of this run's net: checked before the run folder is
// made and the run makes its colons
void CheckStartPolicy(const std::string& what, const std::string& policy, const TrainConfig& cfg) {
  const std::string hint = "; hint: name a policy checkpoint of this net (e.g. assets/policies/dvc_c0.ckpt), "
                           "relative to where colonsim runs";
  nn::NetConfig net;
  try {
    net = nn::ReadCheckpointConfig(policy);
  } catch (const Error& e) {
    throw Error(what + ": " + std::string(e.what()) + hint);
  }
  if (!(net == cfg.net)) throw Error(what + ": " + policy + " holds a different net from this run's" + hint);
}

}  // namespace

TrainSummary Train(const TrainOptions& opt, const std::atomic<bool>* stop,
                   const std::function<void(const std::string&)>& on_checkpoint) {
  if (opt.resume && !opt.from_checkpoint.empty())
    throw Error("run folder " + opt.out_dir + ": asked to resume it and to branch it from " + opt.from_checkpoint +
                "; hint: resume continues this run, a branch starts a new one from another run's checkpoint: "
                "choose one");
  TrainConfig cfg = LoadTrainConfig(opt.config_path);
  if (opt.seed_override >= 0) cfg.ppo.seed = static_cast<uint64_t>(opt.seed_override);
  if (!opt.from_checkpoint.empty())
    CheckStartPolicy("--from", opt.from_checkpoint, cfg);
  else if (!opt.resume && !cfg.ppo.init_policy.empty())
    CheckStartPolicy("ppo.init_policy", cfg.ppo.init_policy, cfg);
  Trainer trainer(cfg, opt, stop, on_checkpoint);
  return trainer.Run();
}

}  // namespace colonsim::rl
