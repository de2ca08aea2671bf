#!/usr/bin/python3
"""PyTorch's samples/s for the rows bench_nn measures, same network (ML-Agents'
simple visual encoder + LSTM, written the ordinary PyTorch way: nn.Conv2d,
nn.Linear, nn.LSTM), same thread count, same cut of the training batch.

  /usr/bin/python3 tools/bench_torch.py [--threads T] [--seconds S] [--input 128]
Prints "<row> <samples/s>": infer_b1, infer_b8 (one env step, no_grad),
train_b64 (one 64-step sequence: forward, backward, grad clip, Adam) and
train_b64_4x16 (4 sequences of 16).
"""
import argparse
import time

import torch
import torch.nn.functional as F


class Net(torch.nn.Module):
    def __init__(self, s):
        super().__init__()
        p2 = ((s - 8) // 4 + 1 - 4) // 2 + 1
        self.conv1 = torch.nn.Conv2d(3, 16, 8, 4)
        self.conv2 = torch.nn.Conv2d(16, 32, 4, 2)
        self.fc = torch.nn.Linear(32 * p2 * p2, 128)
        self.lstm = torch.nn.LSTM(128, 128, batch_first=True)
        self.pi = torch.nn.Linear(128, 9)
        self.v = torch.nn.Linear(128, 1)

    def forward(self, obs, h, c, B, L):
        # obs: uint8 [B*L, S, S, 3] as colonsim gets it; scaling is part of the work
        x = obs.permute(0, 3, 1, 2).float().div(255)
        x = F.relu(self.conv2(F.relu(self.conv1(x))))
        x = F.relu(self.fc(x.flatten(1)))
        y, (h, c) = self.lstm(x.view(B, L, -1), (h, c))
        y = y.reshape(B * L, -1)
        return self.pi(y), self.v(y).squeeze(1), h, c


def rate(f, samples, seconds):
    for _ in range(3):
        f()
    rates = []
    for _ in range(5):
        t0, calls = time.perf_counter(), 0
        while True:
            f()
            calls += 1
            el = time.perf_counter() - t0
            if el >= seconds / 5:
                break
        rates.append(calls * samples / el)
    return sorted(rates)[2]  # median of 5, as bench_nn


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--input", type=int, default=128)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    net = Net(a.input)
    obs = torch.randint(0, 256, (64, a.input, a.input, 3), dtype=torch.uint8)
    opt = torch.optim.Adam(net.parameters(), lr=1e-5)
    dl, dv = torch.randn(64, 9) * 1e-2, torch.randn(64) * 1e-2

    def infer(n):
        with torch.no_grad():
            h = torch.zeros(1, n, 128)
            net(obs[:n], h, h, n, 1)

    def train(B, L):
        h = torch.zeros(1, B, 128)
        logits, value, _, _ = net(obs, h, h, B, L)
        loss = (logits * dl).sum() + (value * dv).sum()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 0.5)
        opt.step()

    print(f"infer_b1 {rate(lambda: infer(1), 1, a.seconds):.1f}")
    print(f"infer_b8 {rate(lambda: infer(8), 8, a.seconds):.1f}")
    print(f"train_b64 {rate(lambda: train(1, 64), 64, a.seconds):.1f}")
    print(f"train_b64_4x16 {rate(lambda: train(4, 16), 64, a.seconds):.1f}")


if __name__ == "__main__":
    main()
