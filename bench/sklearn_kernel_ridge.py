#!/usr/bin/python3
"""Side-by-side: lspbd's exact LS-SVM fit against scikit-learn KernelRidge on the same data and cores.

KernelRidge solves (K + a I) c = y without a bias; with a = 1/C and gamma = 1/sigma^2 it is the same
kernel system as LS-SVM's K + I/C (lspbd also solves for the bias, one more right-hand side). Both sides
run in their own process with the same thread setting (OPENBLAS_NUM_THREADS / OMP_NUM_THREADS as given
in the environment, default: every core), are timed best of R, and report their peak extra memory: the
high-water resident memory minus the resident memory just before the first fit.
Usage: sklearn_kernel_ridge.py BIN_DIR [N ...]
Run with LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread so NumPy uses OpenBLAS (bench/run does).
"""
import json
import os
import subprocess
import sys
import tempfile

SIGMA, C = 300.0, 16.0

SKLEARN_CHILD = r"""
import json, sys, time
import numpy as np
from sklearn.kernel_ridge import KernelRidge
def status_mb(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return float(line.split()[1]) / 1024
X = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
Y = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1)
repeats, sigma, C = int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
model = KernelRidge(alpha=1.0 / C, kernel="rbf", gamma=1.0 / sigma**2)
before = status_mb("VmRSS")
best = float("inf")
for _ in range(repeats):
    t0 = time.perf_counter()
    model.fit(X, Y)
    best = min(best, time.perf_counter() - t0)
print(json.dumps({"seconds": best, "peak_extra_mb": status_mb("VmHWM") - before}))
"""


def blas_in_use():
    out = subprocess.run([sys.executable, "-c", "from threadpoolctl import threadpool_info; import json, numpy;"
                          "print(json.dumps(threadpool_info()))"], capture_output=True, text=True)
    try:
        return ", ".join(f"{i['internal_api']} {i['num_threads']} threads" for i in json.loads(out.stdout))
    except (ValueError, KeyError):
        return "unknown"


def main():
    bin_dir = sys.argv[1]
    sizes = [int(a) for a in sys.argv[2:]] or [500, 1000, 2000, 4000]
    rows = []
    for n in sizes:
        repeats = 5 if n <= 2000 else 3
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([os.path.join(bin_dir, "lspbd_bench_data"), str(n), tmp], check=True)
            sk = json.loads(subprocess.run(
                [sys.executable, "-c", SKLEARN_CHILD, os.path.join(tmp, "X.csv"), os.path.join(tmp, "Y.csv"),
                 str(repeats), str(SIGMA), str(C)], check=True, capture_output=True, text=True).stdout)
        ours = json.loads(subprocess.run([os.path.join(bin_dir, "lspbd_bench_fit"), str(n), str(repeats)],
                                         check=True, capture_output=True, text=True).stdout)
        rows.append((n, ours, sk))
    print(f"scikit-learn's BLAS: {blas_in_use()}")
    print("| N | lspbd fit (s) | sklearn KernelRidge fit (s) | sklearn / lspbd | lspbd peak extra (MB) "
          "| sklearn peak extra (MB) |")
    print("|---|---|---|---|---|---|")
    for n, ours, sk in rows:
        print(f"| {n} | {ours['seconds']:.4f} | {sk['seconds']:.4f} | {sk['seconds'] / ours['seconds']:.2f} "
              f"| {ours['peak_extra_mb']:.0f} | {sk['peak_extra_mb']:.0f} |")


if __name__ == "__main__":
    main()
