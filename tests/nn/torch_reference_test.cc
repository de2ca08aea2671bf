// Exports a net, fixed inputs, its outputs and its PPO-loss gradients, and
// has tools/torch_reference.py recompute them in PyTorch (tolerance 1e-4
// relative per tensor). Skipped where /usr/bin/python3 cannot import torch.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "colonsim/nn/checkpoint.h"
#include "nn_test_util.h"

namespace colonsim::nn {
namespace {

namespace fs = std::filesystem;

// writes one bundle: the paper's layout at `c`, B x L steps with a reset and padding
void Export(const NetConfig& c, int B, int L, const std::string& prefix) {
  Net net(c, 2);
  net.InitParams(21);
  for (const auto& t : net.layout())  // a sharper policy, so the loss has real gradients
    if (t.name == "pi_w")
      for (size_t i = 0; i < t.size(); ++i) net.params()[t.offset + i] *= 30;
  test::BatchData d = test::RandomBatch(net.shape(), c, B, L, 4);
  d.start[2] = 1;
  d.mask[B * L - 1] = 0;
  const int N = B * L, A = net.shape().act_dim, S = c.input_size, nb = net.shape().num_branches;
  std::vector<float> logits(N * A), value(N), dl(N * A), dv(N);
  net.ZeroGrads();
  net.TrainForward(d.View(), logits.data(), value.data());
  test::PpoLoss<float>(c, d, logits.data(), value.data(), dl.data(), dv.data());
  net.TrainBackward(dl.data(), dv.data());
  TensorBundle b;
  AddNetToBundle(net, true, &b);
  const int32_t shape[2] = {B, L};
  b.Add("in/shape", shape, {2});
  b.Add("in/obs", d.obs.data(), {N, S, S, 3});
  b.Add("in/h0", d.h0.data(), {B, c.lstm});
  b.Add("in/c0", d.c0.data(), {B, c.lstm});
  b.Add("in/mask", d.mask.data(), {N});
  b.Add("in/start", d.start.data(), {N});
  b.Add("in/prev", d.prev.data(), {N, nb});
  b.Add("in/actions", d.actions.data(), {N, nb});
  std::vector<float> old(d.old_logp.begin(), d.old_logp.end()), adv(d.adv.begin(), d.adv.end()),
      ret(d.ret.begin(), d.ret.end());
  b.Add("in/old_logp", old.data(), {N});
  b.Add("in/adv", adv.data(), {N});
  b.Add("in/ret", ret.data(), {N});
  b.Add("out/logits", logits.data(), {N, A});
  b.Add("out/value", value.data(), {N});
  b.Write(prefix);
}

TEST(NnTorchReferenceTest, MatchesPyTorch) {
  if (std::system("/usr/bin/python3 -c 'import torch' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-torch is not importable from /usr/bin/python3 (apt-get install "
                    "python3-torch libopenblas0-pthread to run this check)";
  const fs::path dir = fs::temp_directory_path() / ("colonsim_nn_torch_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  NetConfig paper;  // 128x128, relu, no previous action
  NetConfig variant;
  variant.input_size = 84, variant.activation = Activation::kSwish, variant.use_prev_action = true;
  NetConfig elu = variant;
  elu.activation = Activation::kElu, elu.use_prev_action = false;
  Export(paper, 2, 4, (dir / "paper").string());
  Export(variant, 3, 5, (dir / "swish_prev").string());
  Export(elu, 1, 6, (dir / "elu").string());
  const std::string cmd = "/usr/bin/python3 " COLONSIM_ROOT "/tools/torch_reference.py " +
                          (dir / "paper").string() + " " + (dir / "swish_prev").string() + " " +
                          (dir / "elu").string();
  const int rc = std::system(cmd.c_str());
  fs::remove_all(dir);
  EXPECT_EQ(rc, 0) << cmd;
}

}  // namespace
}  // namespace colonsim::nn
