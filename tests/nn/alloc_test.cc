// Steady-state inference must not allocate: malloc is interposed for this
// test binary and counted around Infer (N = 1, 8, 64) and a training step.
// Training may take Eigen's few packing buffers for its large products
// (reused heap blocks: no syscalls, no page faults), nothing per sample.
#include <gtest/gtest.h>

#include "../common/malloc_counter.h"

#include <atomic>
#include <cstdlib>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"
#include "nn_test_util.h"


namespace colonsim::nn {
namespace {

TEST(NnAllocTest, SteadyStateStepsDoNotAllocate) {
  NetConfig c;
  for (int threads : {1, 2}) {
    Net net(c, threads);
    net.ReserveInference(64);
    test::BatchData d = test::RandomBatch(net.shape(), c, 64, 1, 3);
    std::vector<float> l(64 * 9), v(64), h(64 * 128), cs(64 * 128), dl(64 * 9, 0.01f), dv(64, 0.01f);
    Adam adam(net.buffer_size());
    SeqBatch seq = d.View();
    auto train = [&] {
      seq.num_seqs = 1, seq.seq_len = 64, seq.prev_actions = nullptr;
      net.TrainForward(seq, l.data(), v.data());
      net.TrainBackward(dl.data(), dv.data());
      adam.Step(net.params(), net.grads(), 1e-4f, net.pool(), ClipScale(GradNorm(net.grads(), net.buffer_size()), 0.5f), true);
    };
    for (int n : {1, 8, 64}) {
      SeqBatch in = d.View();
      in.num_seqs = n, in.prev_actions = nullptr;
      net.Infer(in, l.data(), v.data(), h.data(), cs.data());  // warm-up
      const long before = testing::MallocCount();
      for (int k = 0; k < 3; ++k) net.Infer(in, l.data(), v.data(), h.data(), cs.data());
      EXPECT_EQ(testing::MallocCount() - before, 0) << "Infer n=" << n << " threads=" << threads;
    }
    train();
    const long before = testing::MallocCount();
    train();
    EXPECT_LE(testing::MallocCount() - before, 12) << "training step, threads=" << threads;
  }
}

}  // namespace
}  // namespace colonsim::nn
