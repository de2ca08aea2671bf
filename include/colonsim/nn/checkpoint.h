// Checkpoints of the learner: a versioned little-endian binary file
//   "CSNNCKPT" | u32 version | config | u64 floats | u32 has_adam | i64 step |
//   params | (adam m, v) | u32 CRC-32 of everything before
// written atomically (temp file in the same folder, then rename). And a plain
// tensor bundle (JSON manifest + raw blob) to hand weights to PyTorch.
#ifndef COLONSIM_NN_CHECKPOINT_H_
#define COLONSIM_NN_CHECKPOINT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"

namespace colonsim::nn {

inline constexpr uint32_t kCheckpointVersion = 1;

// ------------------------------- checkpoints --------------------------------
// saves the weights (and Adam's moments and step when adam is given);
// throws Error naming the file when it cannot be written
void SaveCheckpoint(const std::string& path, const Net& net, const Adam* adam);
// the config stored in a checkpoint, to build a matching Net before loading
NetConfig ReadCheckpointConfig(const std::string& path);
// loads into net (and adam when given and stored). A missing, truncated,
// corrupt (CRC), foreign (magic), newer (version) or mismatched (config)
// file throws Error naming it; net and adam are untouched then.
void LoadCheckpoint(const std::string& path, Net* net, Adam* adam);

// CRC-32 (IEEE, as zlib) of n bytes, continuing from crc
uint32_t Crc32(const void* data, size_t n, uint32_t crc = 0);

// --------------------------------- bundles ----------------------------------
// Named tensors for tools outside C++: prefix.json lists name, dtype
// (f32/u8/i32), shape and byte offset into prefix.bin. Data is copied.
class TensorBundle {
 public:
  void Add(const std::string& name, const float* data, std::vector<int> shape);
  void Add(const std::string& name, const uint8_t* data, std::vector<int> shape);
  void Add(const std::string& name, const int32_t* data, std::vector<int> shape);
  // a JSON value stored under "meta" (e.g. the net config)
  void SetMeta(const std::string& json) { meta_ = json; }
  // writes prefix.bin and prefix.json (atomically, each); throws Error naming
  // the file on failure
  void Write(const std::string& prefix) const;
  // reads both back; a missing file, malformed JSON, a missing key or a
  // tensor outside the blob throws Error naming the file
  static TensorBundle Read(const std::string& prefix);
  // the data of the tensor named (with its dtype and shape), or nullptr
  const char* Find(const std::string& name, std::string* dtype, std::vector<int>* shape) const;
  const std::string& meta() const { return meta_; }

 private:
  struct Entry {
    std::string name, dtype;
    std::vector<int> shape;
    size_t offset, bytes;
  };
  void AddRaw(const std::string& name, const char* dtype, const void* data, size_t elem,
              std::vector<int> shape);
  std::vector<Entry> entries_;
  std::vector<char> blob_;
  std::string meta_ = "{}";
};

// the net's config as JSON (for bundles): input_size, activation,
// use_prev_action, hidden, lstm, branches
std::string NetConfigJson(const NetConfig& c);
// the reverse; throws Error naming `origin` on malformed JSON, a missing key
// or an invalid config
NetConfig NetConfigFromJson(const std::string& json, const std::string& origin);
// adds every parameter tensor as "param/<name>" (our layout: see ParamLayout),
// and optionally the gradients as "grad/<name>", with the config as meta
void AddNetToBundle(const Net& net, bool with_grads, TensorBundle* bundle);

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_CHECKPOINT_H_
