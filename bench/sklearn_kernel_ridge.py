#!/usr/bin/python3
"""Side-by-side: lspbd's LS-SVM fit against scikit-learn KernelRidge on the same data, one thread.

KernelRidge solves (K + a I) c = y without a bias; with a = 1/C and gamma = 1/sigma^2 it is the same
kernel system as LS-SVM's K + I/C (lspbd also solves for the bias, one more right-hand side).
Usage: sklearn_kernel_ridge.py BIN_DIR [N ...]   (run with OMP/OPENBLAS threads = 1 for one core)
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from sklearn.kernel_ridge import KernelRidge

SIGMA, C = 300.0, 16.0


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    bin_dir = sys.argv[1]
    sizes = [int(a) for a in sys.argv[2:]] or [500, 1000, 2000, 4000]
    rows = []
    for n in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([os.path.join(bin_dir, "lspbd_bench_data"), str(n), tmp], check=True)
            X = np.loadtxt(os.path.join(tmp, "X.csv"), delimiter=",", skiprows=1)
            Y = np.loadtxt(os.path.join(tmp, "Y.csv"), delimiter=",", skiprows=1)
            model = KernelRidge(alpha=1.0 / C, kernel="rbf", gamma=1.0 / SIGMA**2)
            repeats = 5 if n <= 2000 else 3
            sk = best_of(lambda: model.fit(X, Y), repeats)
            # lspbd through its CLI includes CSV parsing; time the library through the benchmark instead.
            out = subprocess.run(
                [os.path.join(bin_dir, "lspbd_bench_lssvm"), f"--benchmark_filter=BM_Fit/{n}/",
                 "--benchmark_format=json"],
                check=True, capture_output=True, text=True).stdout
            ours = json.loads(out)["benchmarks"][0]["real_time"] / 1e3  # ms -> s
            rows.append((n, ours, sk))
    print("| N | lspbd fit (s) | sklearn KernelRidge fit (s) | sklearn / lspbd |")
    print("|---|---|---|---|")
    for n, ours, sk in rows:
        print(f"| {n} | {ours:.4f} | {sk:.4f} | {sk / ours:.2f} |")


if __name__ == "__main__":
    main()
