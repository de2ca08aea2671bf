#include "colonsim/nn/checkpoint.h"

#include <array>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim::nn {

namespace {

using nlohmann::ordered_json;

constexpr char kMagic[8] = {'C', 'S', 'N', 'N', 'C', 'K', 'P', 'T'};

// appends plain little-endian values (the only targets are x86-64 / arm64)
struct Writer {
  std::vector<char> buf;
  template <typename V>
  void Put(const V& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(V));
  }
  void PutBytes(const void* p, size_t n) {
    buf.insert(buf.end(), static_cast<const char*>(p), static_cast<const char*>(p) + n);
  }
};

// reads them back, refusing to run past the end
struct Reader {
  const std::string& buf;
  const std::string& path;
  size_t pos = 0;
  template <typename V>
  V Get() {
    V v;
    GetBytes(&v, sizeof(V));
    return v;
  }
  void GetBytes(void* p, size_t n) {
    if (pos + n > buf.size())
      throw Error("checkpoint " + path + ": truncated (the file ends early; was the copy or "
                  "the save interrupted?)");
    std::memcpy(p, buf.data() + pos, n);
    pos += n;
  }
};

void PutConfig(Writer& w, const NetConfig& c) {
  w.Put<int32_t>(c.input_size), w.Put<int32_t>(int32_t(c.activation));
  w.Put<int32_t>(c.use_prev_action), w.Put<int32_t>(c.hidden), w.Put<int32_t>(c.lstm);
  w.Put<int32_t>(int32_t(c.branches.size()));
  for (int b : c.branches) w.Put<int32_t>(b);
}

NetConfig GetConfig(Reader& r) {
  NetConfig c;
  c.input_size = r.Get<int32_t>();
  const int32_t act = r.Get<int32_t>();
  if (act < 0 || act > 2)
    throw Error("checkpoint " + r.path + ": unknown activation code " + std::to_string(act) +
                " (file from a newer colonsim?)");
  c.activation = Activation(act);
  c.use_prev_action = r.Get<int32_t>() != 0;
  c.hidden = r.Get<int32_t>(), c.lstm = r.Get<int32_t>();
  const int32_t nb = r.Get<int32_t>();
  if (nb < 1 || nb > 8) throw Error("checkpoint " + r.path + ": bad branch count (corrupt file)");
  c.branches.resize(nb);
  for (auto& b : c.branches) b = r.Get<int32_t>();
  // before anything is sized from it: a forged header is named with its file
  c.Validate("checkpoint " + r.path);
  return c;
}

std::string Describe(const NetConfig& c) {
  std::ostringstream s;
  s << "input " << c.input_size << ", " << ActivationName(c.activation) << ", prev_action "
    << c.use_prev_action << ", hidden " << c.hidden << ", lstm " << c.lstm << ", branches";
  for (int b : c.branches) s << " " << b;
  return s.str();
}

// `text` as JSON; Error naming `origin` when it is not
ordered_json ParseJson(const std::string& text, const std::string& origin) {
  ordered_json j = ordered_json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw Error(origin + ": not valid JSON; hint: the file is cut or was edited by hand");
  return j;
}

// checks magic, version and CRC
void CheckFrame(const std::string& buf, const std::string& path) {
  if (buf.size() < sizeof(kMagic) + 8 || std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0)
    throw Error("checkpoint " + path + ": not a colonsim net checkpoint (bad magic; wrong file?)");
  uint32_t version, stored;
  std::memcpy(&version, buf.data() + sizeof(kMagic), 4);
  if (version != kCheckpointVersion)
    throw Error("checkpoint " + path + ": format version " + std::to_string(version) +
                ", this build reads " + std::to_string(kCheckpointVersion) +
                " (use the colonsim that wrote it)");
  std::memcpy(&stored, buf.data() + buf.size() - 4, 4);
  if (Crc32(buf.data(), buf.size() - 4) != stored)
    throw Error("checkpoint " + path + ": CRC mismatch (the file is truncated or corrupt; "
                "use an earlier checkpoint)");
}

}  // namespace

// ------------------------------- CRC-32 -------------------------------------

uint32_t Crc32(const void* data, size_t n, uint32_t crc) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const uint8_t*>(data);
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

// ------------------------------ checkpoints ---------------------------------

void SaveCheckpoint(const std::string& path, const Net& net, const Adam* adam) {
  if (adam && adam->size() != net.buffer_size())
    throw Error("checkpoint " + path + ": the Adam state does not match the net's buffer "
                "(build Adam with net.buffer_size())");
  Writer w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put<uint32_t>(kCheckpointVersion);
  PutConfig(w, net.config());
  w.Put<uint64_t>(net.buffer_size());
  w.Put<uint32_t>(adam != nullptr);
  w.Put<int64_t>(adam ? adam->step() : 0);
  w.PutBytes(net.params(), sizeof(float) * net.buffer_size());
  if (adam) {
    w.PutBytes(adam->m(), sizeof(float) * adam->size());
    w.PutBytes(adam->v(), sizeof(float) * adam->size());
  }
  w.Put<uint32_t>(Crc32(w.buf.data(), w.buf.size()));
  WriteFileAtomic(path, std::string_view(w.buf.data(), w.buf.size()));
}

NetConfig ReadCheckpointConfig(const std::string& path) {
  const std::string buf = ReadFile(path, "checkpoint");
  CheckFrame(buf, path);
  Reader r{buf, path, sizeof(kMagic) + 4};
  return GetConfig(r);
}

void LoadCheckpoint(const std::string& path, Net* net, Adam* adam) {
  const std::string buf = ReadFile(path, "checkpoint");
  CheckFrame(buf, path);
  Reader r{buf, path, sizeof(kMagic) + 4};
  const NetConfig c = GetConfig(r);
  if (!(c == net->config()))
    throw Error("checkpoint " + path + ": made for a different net (" + Describe(c) +
                "; this run: " + Describe(net->config()) + "); build the net from "
                "ReadCheckpointConfig or fix the run config");
  const uint64_t n = r.Get<uint64_t>();
  if (n != net->buffer_size())
    throw Error("checkpoint " + path + ": " + std::to_string(n) + " parameters, the net has " +
                std::to_string(net->buffer_size()) + " (written by another layout version?)");
  const bool has_adam = r.Get<uint32_t>() != 0;
  const int64_t step = r.Get<int64_t>();
  const size_t expect = r.pos + sizeof(float) * n * (has_adam ? 3 : 1) + 4;
  if (buf.size() != expect)
    throw Error("checkpoint " + path + ": size " + std::to_string(buf.size()) + " bytes, " +
                "expected " + std::to_string(expect) + " (corrupt file)");
  if (adam && !has_adam)
    throw Error("checkpoint " + path + ": holds no optimiser state (saved for inference "
                "only); resume from a training checkpoint or start Adam fresh");
  r.GetBytes(net->params(), sizeof(float) * n);
  if (adam && has_adam) {
    if (adam->size() != n)
      throw Error("checkpoint " + path + ": Adam size does not match (build Adam with "
                  "net.buffer_size())");
    r.GetBytes(adam->m(), sizeof(float) * n);
    r.GetBytes(adam->v(), sizeof(float) * n);
    adam->set_step(step);
  }
}

// --------------------------------- bundles ----------------------------------

void TensorBundle::AddRaw(const std::string& name, const char* dtype, const void* data,
                          size_t elem, std::vector<int> shape) {
  size_t count = 1;
  for (int d : shape) count *= size_t(d);
  while (blob_.size() % 64) blob_.push_back(0);  // aligned for numpy views
  Entry e{name, dtype, std::move(shape), blob_.size(), count * elem};
  blob_.insert(blob_.end(), static_cast<const char*>(data),
               static_cast<const char*>(data) + e.bytes);
  entries_.push_back(std::move(e));
}

void TensorBundle::Add(const std::string& n, const float* d, std::vector<int> s) {
  AddRaw(n, "f32", d, 4, std::move(s));
}
void TensorBundle::Add(const std::string& n, const uint8_t* d, std::vector<int> s) {
  AddRaw(n, "u8", d, 1, std::move(s));
}
void TensorBundle::Add(const std::string& n, const int32_t* d, std::vector<int> s) {
  AddRaw(n, "i32", d, 4, std::move(s));
}

void TensorBundle::Write(const std::string& prefix) const {
  const std::string json_path = prefix + ".json";
  ordered_json manifest;
  manifest["meta"] = ordered_json::parse(meta_, nullptr, /*allow_exceptions=*/false);
  if (manifest["meta"].is_discarded())
    throw Error("bundle " + json_path + ": its meta is not valid JSON; hint: pass SetMeta a JSON value");
  manifest["tensors"] = ordered_json::array();
  for (const Entry& e : entries_)
    manifest["tensors"].push_back(
        {{"name", e.name}, {"dtype", e.dtype}, {"shape", e.shape}, {"offset", e.offset}, {"bytes", e.bytes}});
  WriteFileAtomic(prefix + ".bin", std::string_view(blob_.data(), blob_.size()));
  WriteFileAtomic(json_path, manifest.dump(1) + "\n");
}

TensorBundle TensorBundle::Read(const std::string& prefix) {
  const std::string json_path = prefix + ".json";
  const ordered_json manifest = ParseJson(ReadFile(json_path, "bundle manifest"), json_path);
  TensorBundle bundle;
  const std::string bin = ReadFile(prefix + ".bin", "bundle data");
  bundle.blob_.assign(bin.begin(), bin.end());
  try {
    bundle.meta_ = manifest.at("meta").dump();
    for (const ordered_json& t : manifest.at("tensors")) {
      Entry e{t.at("name").get<std::string>(), t.at("dtype").get<std::string>(),
              t.at("shape").get<std::vector<int>>(), t.at("offset").get<size_t>(), t.at("bytes").get<size_t>()};
      if (e.offset > bundle.blob_.size() || e.bytes > bundle.blob_.size() - e.offset)
        throw Error("bundle " + json_path + ": tensor '" + e.name + "' lies outside " + prefix +
                    ".bin; hint: the two files must come from the same Write");
      bundle.entries_.push_back(std::move(e));
    }
  } catch (const ordered_json::exception& e) {
    throw Error("bundle " + json_path + ": malformed manifest (" + e.what() +
                "); hint: expected {\"meta\": ..., \"tensors\": [{name, dtype, shape, offset, bytes}]}");
  }
  return bundle;
}

const char* TensorBundle::Find(const std::string& name, std::string* dtype, std::vector<int>* shape) const {
  for (const Entry& e : entries_)
    if (e.name == name) {
      if (dtype) *dtype = e.dtype;
      if (shape) *shape = e.shape;
      return blob_.data() + e.offset;
    }
  return nullptr;
}

std::string NetConfigJson(const NetConfig& c) {
  const ordered_json j = {{"input_size", c.input_size},
                          {"activation", ActivationName(c.activation)},
                          {"use_prev_action", c.use_prev_action},
                          {"hidden", c.hidden},
                          {"lstm", c.lstm},
                          {"branches", c.branches}};
  return j.dump();
}

NetConfig NetConfigFromJson(const std::string& json, const std::string& origin) {
  const ordered_json j = ParseJson(json, origin);
  NetConfig c;
  try {
    c.input_size = j.at("input_size").get<int>();
    c.activation = ParseActivation(j.at("activation").get<std::string>(), origin);
    c.use_prev_action = j.at("use_prev_action").get<bool>();
    c.hidden = j.at("hidden").get<int>();
    c.lstm = j.at("lstm").get<int>();
    c.branches = j.at("branches").get<std::vector<int>>();
  } catch (const ordered_json::exception& e) {
    throw Error(origin + ": malformed net config (" + e.what() +
                "); hint: expected input_size, activation, use_prev_action, hidden, lstm and branches");
  }
  c.Validate(origin);
  return c;
}

void AddNetToBundle(const Net& net, bool with_grads, TensorBundle* bundle) {
  bundle->SetMeta(NetConfigJson(net.config()));
  for (const auto& t : net.layout()) {
    bundle->Add("param/" + t.name, net.params() + t.offset, {t.rows, t.cols});
    if (with_grads) bundle->Add("grad/" + t.name, net.grads() + t.offset, {t.rows, t.cols});
  }
}

}  // namespace colonsim::nn
