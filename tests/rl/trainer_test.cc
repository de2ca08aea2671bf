#include "colonsim/rl/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <csignal>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>

#include "colonsim/common/error.h"
#include "colonsim/rl/run_store.h"
#include "temp_dir.h"

namespace colonsim::rl {
namespace {
namespace fs = std::filesystem;

// a small run: 2 envs at 64 px, checkpoints every 512 steps
const char* kConfig = COLONSIM_ROOT "/tests/rl/data/tiny_train.yaml";

class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = colonsim::test_util::FreshTempDir("train");
    fs::copy_file(kConfig, dir_ / "cfg.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }
  TrainOptions Options(const std::string& run) const {
    TrainOptions o;
    o.config_path = (dir_ / "cfg.yaml").string();
    o.out_dir = (dir_ / run).string();
    o.rows_every_iterations = 1;
    return o;
  }
  fs::path dir_;
};

// runs `colonsim train` in a child process (a resume is a new process)
int RunTrain(const std::string& args) {
  return std::system((std::string(COLONSIM_BIN) + " train " + args + " > /dev/null 2>&1").c_str());
}

TEST_F(TrainerTest, TrainsChecksPointsAndResumesToTheSameCurve) {
  const std::string cfg = (dir_ / "cfg.yaml").string();
  // uninterrupted
  ASSERT_EQ(RunTrain("--config " + cfg + " --out " + (dir_ / "a").string() + " --curve-every 1"), 0);
  const auto a = ReadCurve((dir_ / "a" / "learning_curve.csv").string());
  ASSERT_EQ(a.size(), 1024u / 128);
  EXPECT_GT(a.back().episodes, 0);  // 200-step episodes ended
  for (const auto& r : a) {
    EXPECT_TRUE(std::isfinite(r.policy_loss));
    EXPECT_TRUE(std::isfinite(r.value_loss));
    EXPECT_GT(r.entropy, 0.0);
  }
  EXPECT_TRUE(fs::exists(dir_ / "a" / "policy.ckpt"));

  // killed (-9) as soon as the first checkpoint exists, then resumed
  const fs::path b = dir_ / "b";
  const pid_t child = fork();
  if (child == 0) {
    execl(COLONSIM_BIN, COLONSIM_BIN, "train", "--config", cfg.c_str(), "--out", b.c_str(), "--curve-every", "1", (char*)nullptr);
    _exit(127);
  }
  for (int k = 0; k < 6000 && !fs::exists(b / "latest.txt"); ++k) usleep(10000);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(fs::exists(b / "latest.txt"));
  EXPECT_FALSE(fs::exists(b / "policy.ckpt")) << "the run finished before it was killed";
  ASSERT_EQ(RunTrain("--config " + cfg + " --out " + b.string() + " --resume --curve-every 1"), 0);
  const auto r = ReadCurve((b / "learning_curve.csv").string());
  ASSERT_EQ(r.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].steps, r[i].steps);
    // to the bit: the encoder's gradient is summed in a fixed order whatever
    // the threads do, and Adam steps every chunk however late a worker wakes
    EXPECT_EQ(a[i].policy_loss, r[i].policy_loss) << "row " << i;
    EXPECT_EQ(a[i].value_loss, r[i].value_loss) << "row " << i;
    EXPECT_EQ(a[i].entropy, r[i].entropy) << "row " << i;
    // NaN: no episode ended in that row
    EXPECT_TRUE(a[i].reward_norm == r[i].reward_norm || (std::isnan(a[i].reward_norm) && std::isnan(r[i].reward_norm)))
        << "row " << i;
  }
  // resuming a finished run, or starting over a run, is refused
  EXPECT_NE(RunTrain("--config " + cfg + " --out " + b.string()), 0);
}

TEST_F(TrainerTest, BadInputFailsBeforeAnyWork) {
  std::ofstream(dir_ / "typo.yaml") << "ppo:\n  learnin_rate: 0.1\nstages:\n  - colons: C0\n";
  TrainOptions o = Options("typo");
  o.config_path = (dir_ / "typo.yaml").string();
  EXPECT_THROW(Train(o, nullptr, nullptr), colonsim::Error);
  EXPECT_FALSE(fs::exists(dir_ / "typo"));

  std::ofstream(dir_ / "nocolon.yaml") << "stages:\n  - colons: C9\n";
  o.config_path = (dir_ / "nocolon.yaml").string();
  EXPECT_THROW(Train(o, nullptr, nullptr), colonsim::Error);

  std::ofstream(dir_ / "range.yaml") << "ppo:\n  gamma: 1.5\nstages:\n  - colons: C0\n";
  o.config_path = (dir_ / "range.yaml").string();
  EXPECT_THROW(Train(o, nullptr, nullptr), colonsim::Error);

  // a --from checkpoint that is not there is named before the run starts
  TrainOptions from = Options("from");
  from.from_checkpoint = (dir_ / "nowhere" / "step_0000000100.ckpt").string();
  try {
    Train(from, nullptr, nullptr);
    ADD_FAILURE() << "a missing --from checkpoint was accepted";
  } catch (const colonsim::Error& e) {
    EXPECT_NE(std::string(e.what()).find("--from: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(from.from_checkpoint), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "from"));

  // a corrupt checkpoint on --resume is refused
  Train(Options("c"), nullptr, nullptr);
  const std::string name = [&] {
    std::ifstream in(dir_ / "c" / "latest.txt");
    std::string s;
    in >> s;
    return s;
  }();
  {
    std::fstream f(dir_ / "c" / "checkpoints" / (name + ".ckpt"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  TrainOptions r = Options("c");
  r.resume = true;
  EXPECT_THROW(Train(r, nullptr, nullptr), colonsim::Error);
}

TEST_F(TrainerTest, ReadsTheShippedCurvesAndNamesABadRow) {
  const auto rows = ReadCurve(COLONSIM_ROOT "/assets/policies/dvc_c0_learning_curve.csv");
  ASSERT_GT(rows.size(), 100u);
  EXPECT_EQ(rows.front().steps, 2560);
  EXPECT_GT(rows.back().steps, rows.front().steps);
  // a column added later reads as NaN from a curve without it
  std::ofstream(dir_ / "old.csv") << "steps,stage,episodes,success\n128,0,1,0.5\n";
  const auto old = ReadCurve((dir_ / "old.csv").string());
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].success, 0.5);
  EXPECT_TRUE(std::isnan(old[0].grad_norm));
  std::ofstream(dir_ / "bad.csv") << "steps,stage,episodes,success\n128,0,1,0.5\n256,0,1,0.5x\n";
  try {
    ReadCurve((dir_ / "bad.csv").string());
    ADD_FAILURE() << "read bad.csv";
  } catch (const colonsim::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv: row 3, column 'success'"), std::string::npos) << e.what();
  }
}

// checkpoints every 256 steps, each kept past a multiple of 512; a second
// run branches from the 512-step one into a C1 stage (a curriculum's fork)
TEST_F(TrainerTest, KeepsBranchPointsAndContinuesFromThem) {
  const std::string small =
      "ppo:\n  num_envs: 2\n  time_horizon: 64\n  sequence_length: 16\n  minibatch_size: 32\n  epochs: 1\n"
      "  checkpoint_every_steps: 256\n  keep_checkpoint_every_steps: 512\n  threads: 1\n"
      "net:\n  input_size: 64\nenv:\n  image_size: 64\n  horizon_steps: 200\n";
  std::ofstream(dir_ / "keep.yaml") << small << "stages:\n  - colons: C0\n    steps: 1024\n";
  std::ofstream(dir_ / "fork.yaml") << small
                                    << "stages:\n  - colons: C0\n    steps: 512\n  - colons: C1\n    steps: 512\n";
  TrainOptions a = Options("a");
  a.config_path = (dir_ / "keep.yaml").string();
  Train(a, nullptr, nullptr);
  std::vector<std::string> kept;
  for (const auto& e : fs::directory_iterator(dir_ / "a" / "checkpoints"))
    if (e.path().extension() == ".ckpt") kept.push_back(e.path().stem().string());
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(kept, (std::vector<std::string>{"step_0000000512", "step_0000001024"}));

  TrainOptions b = Options("b");
  b.config_path = (dir_ / "fork.yaml").string();
  b.from_checkpoint = (dir_ / "a" / "checkpoints" / "step_0000000512.ckpt").string();
  Train(b, nullptr, nullptr);
  const auto ra = ReadCurve((dir_ / "a" / "learning_curve.csv").string());
  const auto rb = ReadCurve((dir_ / "b" / "learning_curve.csv").string());
  ASSERT_EQ(rb.size(), ra.size());
  for (size_t i = 0; i < rb.size(); ++i) {
    EXPECT_EQ(rb[i].steps, ra[i].steps);
    // the first 512 steps are the source run's; then the C1 stage
    EXPECT_EQ(rb[i].stage, rb[i].steps <= 512 ? 0 : 1) << i;
    if (rb[i].steps <= 512) {
      EXPECT_EQ(rb[i].policy_loss, ra[i].policy_loss) << i;
    }
  }
  std::ifstream cfg(dir_ / "b" / "config.yaml");
  std::string first;
  std::getline(cfg, first);
  EXPECT_EQ(first.rfind("# continued from ", 0), 0u) << first;
  EXPECT_TRUE(fs::exists(dir_ / "b" / "policy.ckpt"));

  // a checkpoint shipped with its state and curve beside it (NAME.ckpt,
  // NAME.json, NAME_learning_curve.csv) continues as the run's own does
  fs::create_directories(dir_ / "shipped");
  fs::copy_file(dir_ / "a" / "checkpoints" / "step_0000000512.ckpt", dir_ / "shipped" / "pol.ckpt");
  fs::copy_file(dir_ / "a" / "checkpoints" / "step_0000000512.json", dir_ / "shipped" / "pol.json");
  fs::copy_file(dir_ / "a" / "learning_curve.csv", dir_ / "shipped" / "pol_learning_curve.csv");
  TrainOptions d = Options("d");
  d.config_path = b.config_path;
  d.from_checkpoint = (dir_ / "shipped" / "pol.ckpt").string();
  Train(d, nullptr, nullptr);
  const auto rd = ReadCurve((dir_ / "d" / "learning_curve.csv").string());
  ASSERT_EQ(rd.size(), rb.size());
  for (size_t i = 0; i < rd.size(); ++i) {
    if (rd[i].steps > 512) continue;
    EXPECT_EQ(rd[i].policy_loss, ra[i].policy_loss) << i;
  }

  // --from with --resume, or from nothing, is refused
  TrainOptions c = Options("c");
  c.from_checkpoint = b.from_checkpoint;
  c.resume = true;
  EXPECT_THROW(Train(c, nullptr, nullptr), colonsim::Error);
  c.resume = false;
  c.from_checkpoint = (dir_ / "a" / "checkpoints" / "step_0000000256.ckpt").string();
  EXPECT_THROW(Train(c, nullptr, nullptr), colonsim::Error);
}

// ppo.init_policy: a new run starts from a policy's weights (with learning
// rate 0, held constant, they stay those weights to the bit); a missing or foreign policy is
// refused before the run folder is made
TEST_F(TrainerTest, StartsANewRunFromAPolicysWeights) {
  const std::string small =
      "ppo:\n  num_envs: 2\n  time_horizon: 64\n  sequence_length: 16\n  minibatch_size: 32\n  epochs: 1\n"
      "  threads: 1\n  learning_rate: 0\n  lr_schedule: constant\n  seed: 7\n";
  const std::string rest = "net:\n  input_size: 64\nenv:\n  image_size: 64\n  horizon_steps: 100\n"
                           "stages:\n  - colons: C0\n    steps: 128\n";
  std::ofstream(dir_ / "a.yaml") << small << rest;
  TrainOptions a = Options("a");
  a.config_path = (dir_ / "a.yaml").string();
  Train(a, nullptr, nullptr);
  const std::string source = (dir_ / "a" / "policy.ckpt").string();
  // b and c run with seed 8, so their own random weights would differ
  std::ofstream(dir_ / "b.yaml") << small << "  init_policy: " << source << "\n" << rest;
  std::ofstream(dir_ / "c.yaml") << small << rest;
  for (const char* run : {"b", "c"}) {
    TrainOptions o = Options(run);
    o.config_path = (dir_ / (std::string(run) + ".yaml")).string();
    o.seed_override = 8;
    Train(o, nullptr, nullptr);
  }
  const std::string weights_a = test_util::ReadFile(dir_ / "a" / "policy.ckpt");
  EXPECT_EQ(test_util::ReadFile(dir_ / "b" / "policy.ckpt"), weights_a) << "the run did not start from the policy";
  EXPECT_NE(test_util::ReadFile(dir_ / "c" / "policy.ckpt"), weights_a) << "seed 8's own weights equal seed 7's";

  std::ofstream(dir_ / "missing.yaml") << small << "  init_policy: " << (dir_ / "none.ckpt").string() << "\n" << rest;
  std::ofstream(dir_ / "foreign.yaml") << small << "  init_policy: " << source << "\n"
                                       << "net:\n  input_size: 128\nenv:\n  image_size: 128\n"
                                       << "stages:\n  - colons: C0\n    steps: 128\n";
  for (const char* run : {"missing", "foreign"}) {
    TrainOptions o = Options(run);
    o.config_path = (dir_ / (std::string(run) + ".yaml")).string();
    try {
      Train(o, nullptr, nullptr);
      ADD_FAILURE() << run << ": no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("ppo.init_policy"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / run)) << run;
  }
}

// DVC_gen's shape in small: colons of the realistic family (made on both
// threads), each episode randomised; the curve shows episodes ended on both
// colons' stage
TEST_F(TrainerTest, TrainsOnRealisticColonsWithRandomisation) {
  std::ofstream(dir_ / "gen.yaml")
      << "ppo:\n  num_envs: 2\n  time_horizon: 64\n  sequence_length: 16\n  minibatch_size: 32\n  epochs: 1\n"
         "  threads: 2\nnet:\n  input_size: 64\nenv:\n  image_size: 64\n  horizon_steps: 100\n"
         "randomization:\n  light_power: 0.4\n  noise_levels_max: 6\n  wall_stiffness: 0.5\n  start_tilt_deg: 10\n"
         "stages:\n  - generated: 2\n    family: realistic\n    generated_seed0: 2000\n    steps: 256\n";
  TrainOptions o = Options("gen");
  o.config_path = (dir_ / "gen.yaml").string();
  Train(o, nullptr, nullptr);
  const auto curve = ReadCurve((dir_ / "gen" / "learning_curve.csv").string());
  ASSERT_FALSE(curve.empty());
  EXPECT_EQ(curve.back().steps, 256);
  EXPECT_GT(curve.back().episodes, 0);
  // an unknown family is refused before any work
  std::ofstream(dir_ / "bad.yaml") << "stages:\n  - generated: 2\n    family: fancy\n    steps: 256\n";
  o.config_path = (dir_ / "bad.yaml").string();
  EXPECT_THROW(Train(o, nullptr, nullptr), Error);
}

// kickstarting: the curve reports the cross-entropy to the oracle's
// rotations, which the pull of a heavy teacher term brings down; without a
// teacher it is 0
TEST_F(TrainerTest, TeacherTermPullsThePolicyTowardsTheOracle) {
  std::ofstream(dir_ / "taught.yaml")
      << "ppo:\n  num_envs: 2\n  time_horizon: 64\n  sequence_length: 16\n  minibatch_size: 32\n  epochs: 4\n"
         "  threads: 1\n  learning_rate: 0.001\n  teacher_coef: 5\nnet:\n  input_size: 64\nenv:\n  image_size: 64\n"
         "stages:\n  - colons: C0\n    steps: 1536\n";
  TrainOptions o = Options("taught");
  o.config_path = (dir_ / "taught.yaml").string();
  Train(o, nullptr, nullptr);
  const auto curve = ReadCurve((dir_ / "taught" / "learning_curve.csv").string());
  ASSERT_EQ(curve.size(), 12u);
  for (const auto& r : curve) EXPECT_GT(r.teacher_loss, 0.0);
  const double first = (curve[0].teacher_loss + curve[1].teacher_loss) / 2;
  const double last = (curve[10].teacher_loss + curve[11].teacher_loss) / 2;
  EXPECT_LT(last, 0.8 * first) << "cross-entropy to the oracle from " << first << " to " << last;

  Train(Options("plain"), nullptr, nullptr);
  for (const auto& r : ReadCurve((dir_ / "plain" / "learning_curve.csv").string())) EXPECT_EQ(r.teacher_loss, 0.0);
}

// a run whose curve was written before a column was added resumes: its old
// rows read that column as NaN, the new rows carry it
TEST_F(TrainerTest, ResumesARunWhoseCurveLacksANewerColumn) {
  TrainOptions o = Options("old");
  o.max_steps = 512;  // the tiny config's first checkpoint
  Train(o, nullptr, nullptr);
  const fs::path csv = dir_ / "old" / "learning_curve.csv";
  std::ifstream in(csv);
  std::string old_format, line;
  while (std::getline(in, line)) old_format += line.substr(0, line.rfind(',')) + "\n";  // drop teacher_loss
  in.close();
  std::ofstream(csv) << old_format;
  o.max_steps = -1;
  o.resume = true;
  Train(o, nullptr, nullptr);
  const auto rows = ReadCurve(csv.string());
  ASSERT_EQ(rows.size(), 8u);
  for (const auto& r : rows)
    if (r.steps <= 512) {
      EXPECT_TRUE(std::isnan(r.teacher_loss)) << r.steps;
    } else {
      EXPECT_EQ(r.teacher_loss, 0.0) << r.steps;
    }
}

}  // namespace
}  // namespace colonsim::rl
