#!/usr/bin/python3
"""colonsim.VecEnv's throughput from Python beside `colonsim bench env`.

Usage: PYTHONPATH=build/python /usr/bin/python3 tools/python/bench_vec_env.py
           [--colon C1] [--threads 2] [--envs 4] [--steps 1000] [--bin build/src/app/colonsim]

Both step the same envs (colon, count, threads, default config) under random
actions for the same number of steps per env; prints `key: value` lines and
the ratio python / C++ (the goal: >= 0.9). The C++ bench runs first, then the
Python one, then the C++ one again, so a change of machine load shows.
"""
import argparse
import os
import re
import subprocess
import time

import numpy as np

import colonsim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def cpp_steps_per_s(args):
    out = subprocess.run([args.bin, "bench", "env", "--colon", args.colon, "--threads", str(args.threads),
                          "--envs", str(args.envs), "--steps", str(args.steps)],
                         check=True, capture_output=True, text=True).stdout
    return float(re.search(r"env_steps_per_s: ([0-9.]+)", out).group(1))


def python_steps_per_s(args):
    vec = colonsim.VecEnv([args.colon], num_envs=args.envs, threads=args.threads, seed=1)
    vec.reset()
    rng = np.random.default_rng(2)
    t0 = time.perf_counter()
    for _ in range(args.steps):
        vec.step(rng.integers(0, 3, (args.envs, 3)))
    return args.steps * args.envs / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--colon", default="C1")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--steps", type=int, default=1000, help="steps per env")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "src", "app", "colonsim"))
    args = p.parse_args()
    cpp_a = cpp_steps_per_s(args)
    py = python_steps_per_s(args)
    cpp_b = cpp_steps_per_s(args)
    cpp = (cpp_a + cpp_b) / 2
    print(f"colon: {args.colon}\nthreads: {args.threads}\nenvs: {args.envs}\nsteps: {args.steps}")
    print(f"cpp_env_steps_per_s: {cpp_a:.1f} {cpp_b:.1f}")
    print(f"python_env_steps_per_s: {py:.1f}")
    print(f"ratio_python_over_cpp: {py / cpp:.3f}")


if __name__ == "__main__":
    main()
