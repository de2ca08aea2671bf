#include "colonsim/nn/net_config.h"

#include "colonsim/common/config.h"
#include "colonsim/common/error.h"

namespace colonsim::nn {

const char* ActivationName(Activation a) {
  switch (a) {
    case Activation::kRelu: return "relu";
    case Activation::kElu: return "elu";
    case Activation::kSwish: return "swish";
    case Activation::kIdentity: return "identity";
  }
  return "?";
}

Activation ParseActivation(const std::string& name, const std::string& origin) {
  if (name == "relu") return Activation::kRelu;
  if (name == "elu") return Activation::kElu;
  if (name == "swish") return Activation::kSwish;
  throw Error(origin + ": unknown activation '" + name + "' (use relu, elu or swish)");
}

void NetConfig::Validate(const std::string& origin) const {
  ComputeShape(*this, origin);
}

NetShape ComputeShape(const NetConfig& c, const std::string& origin) {
  if (c.input_size < 36 || c.input_size > 1024)
    throw Error(origin + ": input_size " + std::to_string(c.input_size) +
                " is outside [36, 1024] (the paper uses 128; 84 also works)");
  if (c.hidden < 1 || c.hidden > 4096 || c.lstm < 1 || c.lstm > 4096)
    throw Error(origin + ": hidden and lstm must be in [1, 4096] (the paper uses 128)");
  if (c.branches != std::vector<int>(kNumBranches, kBranchSize)) {
    std::string got;
    for (int b : c.branches) got += " " + std::to_string(b);
    throw Error(origin + ": branches are" + (got.empty() ? " none" : got) +
                "; hint: the task has three branches of three actions (pitch, yaw, roll: -1, 0, +1), "
                "branches 3 3 3");
  }
  NetShape s;
  s.act_dim = kNumBranches * kBranchSize;
  s.num_branches = kNumBranches;
  s.s0 = c.input_size;
  s.p1 = (s.s0 - kConv1K) / kConv1Stride + 1;
  s.p2 = (s.p1 - kConv2K) / kConv2Stride + 1;
  s.k1 = kConv1K * kConv1K * kInChannels;
  s.k2 = kConv2K * kConv2K * kConv1Out;
  s.flat = s.p2 * s.p2 * kConv2Out;
  s.hidden = c.hidden;
  s.lstm = c.lstm;
  s.prev_dim = c.use_prev_action ? s.act_dim : 0;
  s.lstm_in = s.hidden + s.prev_dim;
  return s;
}

NetConfig FromConfig(const Config& section) {
  NetConfig c;
  // pixels per side of the square observation (paper: 1024 rendered, downscaled to 128)
  c.input_size = section.GetInt("input_size", c.input_size, 36, 1024);
  // conv/dense non-linearity (paper: rectified units; ML-Agents offers elu/swish too)
  c.activation = ParseActivation(
      section.GetChoice("activation", ActivationName(c.activation), {"relu", "elu", "swish"}),
      section.where());
  // previous actions (one-hot) join the LSTM input (ML-Agents memory networks do; ours: off)
  c.use_prev_action = section.GetBool("use_prev_action", c.use_prev_action);
  // dense units after the convs (paper: 128)
  c.hidden = section.GetInt("hidden", c.hidden, 1, 4096);
  // LSTM units (paper: 128)
  c.lstm = section.GetInt("lstm", c.lstm, 1, 4096);
  c.Validate(section.where());
  return c;
}

}  // namespace colonsim::nn
