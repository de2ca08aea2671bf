// Samples per second of the learner's network on this machine: inference at
// batch 1 and 8 (one env step each), and a training step on 64 samples = one
// sequence of 64 steps (the trainer's sequence length, ML-Agents' default);
// train_b64_4x16 cuts the same 64 samples into 4 sequences of 16. A training
// step is the forward and then rl::BackwardAndStep (backward, clipping, Adam),
// the function the learner runs on each minibatch; the loss gradient is fixed
// (the PPO loss of 64 samples costs microseconds). Prints "<row> <samples/s>"
// per row.
//   bench_nn [--threads T] [--seconds S] [--input 128] [--only ROW] [--cpu]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"
#include "colonsim/rl/gradient_step.h"

namespace {

using colonsim::nn::Adam;
using colonsim::nn::Net;
using colonsim::nn::NetConfig;
using colonsim::nn::SeqBatch;

bool g_cpu_clock = false;  // --cpu: per process CPU second (for tuning on a busy machine)

double Now() {
  if (!g_cpu_clock)
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// median over 5 trials of `seconds`/5 each: samples per second of f
double Rate(const std::function<void()>& f, int samples_per_call, double seconds) {
  for (int i = 0; i < 3; ++i) f();  // warm caches and buffers
  std::vector<double> rates;
  for (int trial = 0; trial < 5; ++trial) {
    const double t0 = Now();
    int calls = 0;
    double el = 0;
    do {
      f();
      ++calls;
      el = Now() - t0;
    } while (el < seconds / 5);
    rates.push_back(calls * samples_per_call / el);
  }
  std::sort(rates.begin(), rates.end());
  return rates[2];
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1, input = 128;
  std::string only;  // run one row (profiling)
  double seconds = 2.0;
  for (int i = 1; i < argc; i += 2) {
    if (!std::strcmp(argv[i], "--cpu")) {
      g_cpu_clock = true, --i;
      continue;
    }
    if (i + 1 >= argc) break;
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--input")) input = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--only")) only = argv[i + 1];
    else {
      std::fprintf(stderr, "bench_nn: unknown option %s (use --threads, --seconds, --input, --only ROW)\n", argv[i]);
      return 2;
    }
  }
  NetConfig c;
  c.input_size = input;
  Net net(c, threads);
  const int H = c.lstm, A = net.shape().act_dim;
  const size_t img = size_t(input) * input * 3;
  std::mt19937 rng(1);
  std::vector<uint8_t> obs(64 * img);
  for (auto& v : obs) v = uint8_t(rng() & 255);
  std::vector<float> h(64 * H, 0.1f), cs(64 * H, 0.1f), logits(64 * A), value(64);
  std::vector<float> dl(64 * A), dv(64);
  for (auto& v : dl) v = float(int(rng() % 200) - 100) * 1e-4f;
  for (auto& v : dv) v = float(int(rng() % 200) - 100) * 1e-4f;
  net.ReserveInference(64);

  auto infer = [&](int n) {
    SeqBatch in;
    in.num_seqs = n, in.obs = obs.data(), in.h0 = h.data(), in.c0 = cs.data();
    net.Infer(in, logits.data(), value.data(), h.data(), cs.data());
  };
  Adam adam(net.buffer_size());
  net.ZeroGrads();  // BackwardAndStep keeps it zero between steps
  auto train = [&](int B, int L) {
    SeqBatch in;
    in.num_seqs = B, in.seq_len = L, in.obs = obs.data(), in.h0 = h.data(), in.c0 = cs.data();
    net.TrainForward(in, logits.data(), value.data());
    colonsim::rl::BackwardAndStep(&net, &adam, dl.data(), dv.data(), 1e-5f, 0.5f);
  };
  auto row = [&](const char* name, const std::function<void()>& f, int samples) {
    if (only.empty() || only == name) std::printf("%s %.1f\n", name, Rate(f, samples, seconds));
    std::fflush(stdout);
  };
  row("infer_b1", [&] { infer(1); }, 1);
  row("infer_b8", [&] { infer(8); }, 8);
  row("train_b64", [&] { train(1, 64); }, 64);
  row("train_b64_4x16", [&] { train(4, 16); }, 64);
  return 0;
}
