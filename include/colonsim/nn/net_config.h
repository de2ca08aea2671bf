// The shape of the learner's network (the paper's policy, ML-Agents' "simple"
// visual encoder + LSTM), and the derived sizes every other nn file uses.
#ifndef COLONSIM_NN_NET_CONFIG_H_
#define COLONSIM_NN_NET_CONFIG_H_

#include <string>
#include <vector>

namespace colonsim {
class Config;
}

namespace colonsim::nn {

// ------------------------------- activation ---------------------------------
// kIdentity is internal (heads); configs choose among the other three
enum class Activation { kRelu = 0, kElu = 1, kSwish = 2, kIdentity = 3 };

// "relu" / "elu" / "swish"
const char* ActivationName(Activation a);
// the inverse of ActivationName; throws Error naming `origin` on an unknown name
Activation ParseActivation(const std::string& name, const std::string& origin);

// ------------------------------- action space -------------------------------
// The task's actions: three branches (pitch, yaw, roll), each of three actions
// (rotate -1, 0 or +1). The net's layers take any branch sizes, but the
// learner and the policy runner take exactly these, so ComputeShape refuses
// any other `branches`.
inline constexpr int kNumBranches = 3;
inline constexpr int kBranchSize = 3;

// --------------------------------- config -----------------------------------
struct NetConfig {
  int input_size = 128;           // square RGB input, pixels per side (paper: 128)
  Activation activation = Activation::kRelu;  // conv and dense layers (paper: rectified)
  bool use_prev_action = false;   // previous actions (one-hot) join the LSTM input
  int hidden = 128;               // dense layer after the convs (paper)
  int lstm = 128;                 // LSTM units (paper)
  std::vector<int> branches = std::vector<int>(kNumBranches, kBranchSize);  // action branches: 3 3 3 only

  // throws Error (naming `origin`) when the sizes cannot make a network or
  // the branches are not the task's
  void Validate(const std::string& origin) const;
  bool operator==(const NetConfig& o) const = default;
};

// reads a `net:` section of a run config (strict: unknown keys are errors)
NetConfig FromConfig(const Config& section);

// --------------------------- derived fixed sizes ----------------------------
// Conv1 16 x (8x8, stride 4), conv2 32 x (4x4, stride 2), valid padding.
inline constexpr int kConv1Out = 16, kConv1K = 8, kConv1Stride = 4;
inline constexpr int kConv2Out = 32, kConv2K = 4, kConv2Stride = 2;
inline constexpr int kInChannels = 3;

struct NetShape {
  int s0 = 0;       // input side
  int p1 = 0;       // conv1 output side
  int p2 = 0;       // conv2 output side
  int k1 = 0;       // conv1 patch length 8*8*3
  int k2 = 0;       // conv2 patch length 4*4*16
  int flat = 0;     // conv2 output flattened, HWC order: p2*p2*32
  int hidden = 0;
  int lstm = 0;
  int act_dim = 0;  // sum of branch sizes (logits per sample)
  int prev_dim = 0; // act_dim when previous actions are an input, else 0
  int lstm_in = 0;  // hidden + prev_dim
  int num_branches = 0;
};

// derives the layer sizes; throws Error naming `origin` if the input is too
// small or the branches are not kNumBranches of kBranchSize
NetShape ComputeShape(const NetConfig& c, const std::string& origin = "NetConfig");

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_NET_CONFIG_H_
