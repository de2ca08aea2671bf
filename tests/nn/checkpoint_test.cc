// Checkpoints round-trip and refuse bad files; Adam and clipping do what
// PyTorch's do.
#include "colonsim/nn/checkpoint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "colonsim/common/error.h"
#include "colonsim/common/thread_pool.h"

namespace colonsim::nn {
namespace {

namespace fs = std::filesystem;

class NnCheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("colonsim_nn_ckpt_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    c_.input_size = 84;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }
  // expects an Error whose message names the file and contains `what`
  void ExpectRefused(const std::string& path, Net* net, const char* what) {
    try {
      LoadCheckpoint(path, net, nullptr);
      ADD_FAILURE() << "loaded " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
  NetConfig c_;
};

TEST_F(NnCheckpointTest, RoundTripsWeightsAndAdam) {
  Net a(c_);
  a.InitParams(5);
  Adam adam(a.buffer_size());
  for (size_t i = 0; i < a.buffer_size(); ++i) a.grads()[i] = std::sin(float(i));
  adam.Step(a.params(), a.grads(), 1e-3f);
  adam.Step(a.params(), a.grads(), 1e-3f);
  const std::string p = Path("net.ckpt");
  SaveCheckpoint(p, a, &adam);
  SaveCheckpoint(p, a, &adam);  // overwriting is fine
  for (const auto& e : fs::directory_iterator(dir_))  // no temp file left behind
    EXPECT_EQ(e.path().filename(), "net.ckpt");
  EXPECT_EQ(ReadCheckpointConfig(p), c_);
  Net b(c_);
  Adam adam2(b.buffer_size());
  LoadCheckpoint(p, &b, &adam2);
  EXPECT_EQ(adam2.step(), 2);
  for (size_t i = 0; i < a.buffer_size(); ++i) {
    ASSERT_EQ(a.params()[i], b.params()[i]);
    ASSERT_EQ(adam.m()[i], adam2.m()[i]);
    ASSERT_EQ(adam.v()[i], adam2.v()[i]);
  }
  // weights-only checkpoints load for inference, not for resuming Adam
  SaveCheckpoint(Path("w.ckpt"), a, nullptr);
  LoadCheckpoint(Path("w.ckpt"), &b, nullptr);
  EXPECT_THROW(LoadCheckpoint(Path("w.ckpt"), &b, &adam2), Error);
}

TEST_F(NnCheckpointTest, RefusesBadFiles) {
  Net a(c_);
  const std::string p = Path("good.ckpt");
  SaveCheckpoint(p, a, nullptr);
  std::ifstream in(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  auto write = [&](const char* name, const std::vector<char>& b) {
    std::ofstream(Path(name), std::ios::binary).write(b.data(), std::streamsize(b.size()));
    return Path(name);
  };
  Net b(c_);
  b.InitParams(99);
  const float before = b.params()[100];
  ExpectRefused(Path("missing.ckpt"), &b, "No such file");
  ExpectRefused(write("trunc.ckpt", {bytes.begin(), bytes.begin() + bytes.size() / 2}), &b, "CRC");
  ExpectRefused(write("short.ckpt", {bytes.begin(), bytes.begin() + 10}), &b, "magic");
  auto flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x10;
  ExpectRefused(write("flip.ckpt", flipped), &b, "CRC");
  auto foreign = bytes;
  foreign[0] = 'X';
  ExpectRefused(write("foreign.ckpt", foreign), &b, "magic");
  auto newer = bytes;
  newer[8] = 9;
  ExpectRefused(write("newer.ckpt", newer), &b, "version");
  EXPECT_EQ(b.params()[100], before);  // a refused file changes nothing
  NetConfig other = c_;
  other.input_size = 128;
  Net big(other);
  ExpectRefused(p, &big, "different net");
}

TEST_F(NnCheckpointTest, LoadsTheShippedPolicies) {
  // written by an earlier build: the format must keep reading them
  const std::string path = std::string(COLONSIM_ROOT) + "/assets/policies/dvc_c0.ckpt";
  const NetConfig c = ReadCheckpointConfig(path);
  EXPECT_EQ(c, NetConfig());  // the paper's net
  Net net(c);
  LoadCheckpoint(path, &net, nullptr);
  double norm = 0;
  for (size_t i = 0; i < net.buffer_size(); ++i) norm += double(net.params()[i]) * net.params()[i];
  EXPECT_GT(norm, 1.0);
}

TEST_F(NnCheckpointTest, BundleRoundTripsTensorsAndTheNetConfig) {
  c_.activation = Activation::kSwish, c_.use_prev_action = true;
  Net net(c_);
  net.InitParams(3);
  TensorBundle b;
  AddNetToBundle(net, false, &b);
  const int32_t shape[2] = {4, 5};
  b.Add("in/shape", shape, {2});
  b.Write(Path("b"));
  const TensorBundle back = TensorBundle::Read(Path("b"));
  EXPECT_EQ(NetConfigFromJson(back.meta(), "meta"), c_);
  std::string dtype;
  std::vector<int> dims;
  const char* data = back.Find("in/shape", &dtype, &dims);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(dtype, "i32");
  EXPECT_EQ(dims, std::vector<int>{2});
  EXPECT_EQ(std::memcmp(data, shape, sizeof shape), 0);
  const auto& first = net.layout().front();
  data = back.Find("param/" + first.name, &dtype, &dims);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(dims, (std::vector<int>{first.rows, first.cols}));
  EXPECT_EQ(std::memcmp(data, net.params() + first.offset, first.size() * sizeof(float)), 0);
  EXPECT_EQ(back.Find("none", nullptr, nullptr), nullptr);
}

TEST_F(NnCheckpointTest, ReadsAManifestInTheHandWrittenLayout) {
  // a manifest laid out as earlier builds wrote it, key for key
  std::ofstream(Path("old.json")) << R"({"meta": {"input_size": 84, "activation": "relu", "use_prev_action": false, "hidden": 128, "lstm": 128, "branches": [3, 3, 3]},
 "tensors": [
  {"name": "in/x", "dtype": "f32", "shape": [2], "offset": 0, "bytes": 8}
 ]}
)";
  const float x[2] = {1.5f, -2.f};
  std::ofstream(Path("old.bin"), std::ios::binary).write(reinterpret_cast<const char*>(x), sizeof x);
  const TensorBundle b = TensorBundle::Read(Path("old"));
  EXPECT_EQ(NetConfigFromJson(b.meta(), "old.json"), c_);
  const char* data = b.Find("in/x", nullptr, nullptr);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(std::memcmp(data, x, sizeof x), 0);
}

TEST_F(NnCheckpointTest, AMalformedManifestNamesTheFile) {
  std::ofstream(Path("x.bin")) << "12345678";
  auto refused = [&](const std::string& manifest, const char* what) {
    std::ofstream(Path("x.json")) << manifest;
    try {
      TensorBundle::Read(Path("x"));
      ADD_FAILURE() << "read " << manifest;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(Path("x.json")), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("hint"), std::string::npos) << e.what();
    }
  };
  refused("{\"meta\": {}, \"tensors\": [", "not valid JSON");
  refused("{\"meta\": {}}", "tensors");
  refused(R"({"meta": {}, "tensors": [{"name": "a", "dtype": "f32", "shape": [2]}]})", "offset");
  refused(R"({"meta": {}, "tensors": [{"name": "a", "dtype": "f32", "shape": "2", "offset": 0, "bytes": 8}]})",
          "malformed");
  refused(R"({"meta": {}, "tensors": [{"name": "a", "dtype": "f32", "shape": [4], "offset": 0, "bytes": 16}]})",
          "outside");
  EXPECT_THROW(NetConfigFromJson(R"({"input_size": 84})", "meta"), Error);
  EXPECT_THROW(NetConfigFromJson(R"({"input_size": 84, "activation": "tanh", "use_prev_action": false,
                                     "hidden": 128, "lstm": 128, "branches": [3]})",
                                 "meta"),
               Error);
}

// three Adam steps against the textbook formula in double
TEST(NnAdamTest, MatchesBiasCorrectedFormula) {
  std::vector<float> p = {1.0f, -2.0f, 0.5f}, g(3);
  std::vector<double> pd(p.begin(), p.end()), m(3, 0), v(3, 0);
  Adam adam(3);
  for (int t = 1; t <= 3; ++t) {
    for (int i = 0; i < 3; ++i) g[i] = float(2 * pd[i] + 0.1 * t);
    adam.Step(p.data(), g.data(), 0.01f);
    for (int i = 0; i < 3; ++i) {
      m[i] = 0.9 * m[i] + 0.1 * g[i];
      v[i] = 0.999 * v[i] + 0.001 * double(g[i]) * g[i];
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.999, t));
      pd[i] -= 0.01 * mh / (std::sqrt(vh) + 1e-8);
    }
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], pd[i], 1e-6);
  EXPECT_EQ(adam.step(), 3);
}

// the fused form (clip factor and zeroing inside Adam's pass) changes nothing else
TEST(NnAdamTest, FusedScaleAndZeroMatchPlainStep) {
  std::vector<float> p1 = {1, 2, 3, 4, 5}, p2 = p1, g1 = {0.5f, -1, 2, 0, 3}, g2 = g1;
  Adam a(5), b(5);
  ThreadPool pool(2);
  for (auto& g : g1) g *= 0.25f;
  a.Step(p1.data(), g1.data(), 0.1f);
  b.Step(p2.data(), g2.data(), 0.1f, &pool, 0.25f, true);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(p1[i], p2[i]);
    EXPECT_EQ(g2[i], 0.0f);
    EXPECT_FLOAT_EQ(a.m()[i], b.m()[i]);
  }
}

TEST(NnClipTest, ScalesOnlyAboveTheLimit) {
  std::vector<float> g = {3.0f, 4.0f};
  EXPECT_FLOAT_EQ(ClipGradNorm(g.data(), 2, 10.0f), 5.0f);
  EXPECT_FLOAT_EQ(g[0], 3.0f);
  EXPECT_FLOAT_EQ(ClipGradNorm(g.data(), 2, 1.0f), 5.0f);
  EXPECT_NEAR(std::hypot(g[0], g[1]), 1.0, 1e-5);
  EXPECT_NEAR(g[0] / g[1], 0.75, 1e-6);
}

TEST(NnCrcTest, KnownValue) {
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);  // the standard check value
}

}  // namespace
}  // namespace colonsim::nn
