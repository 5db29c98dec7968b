#!/usr/bin/env python3
"""scikit-learn reference for the `individual-2k` magnetic-map benchmark.

Fits one GaussianProcessRegressor per field axis with the kernel
RBF * constant + constant + white noise (the thesis's scikit-learn model, the
same SE + constant + Gaussian-noise model as navtwin's `individual`), with
L-BFGS-B hyperparameter optimisation, on the n = 2,000 survey that
`benches/magmap.rs` exports, and prints the fit time, the MSE on the unseen
test points (fit and prediction, wall and CPU seconds) and the process's peak
resident memory as one JSON line.

    MAGMAP_EXPORT=target/magmap-bench MAGMAP_BENCH=individual-2k \\
        cargo bench --bench magmap
    python3 benches/sklearn_reference.py target/magmap-bench [--restarts R]

Peak memory is `ru_maxrss` of this process (Linux: KiB), reported whole and
above the level after loading the data. Not run by CI (it needs Python and
scikit-learn: `pip install scikit-learn`).
"""

import argparse
import json
import os
import resource
import time

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel


def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dir", help="folder with train_2k.csv and test_unseen.csv")
    parser.add_argument(
        "--restarts",
        type=int,
        default=0,
        help="n_restarts_optimizer (scikit-learn's default is 0)",
    )
    args = parser.parse_args()
    train = np.loadtxt(os.path.join(args.dir, "train_2k.csv"), delimiter=",", skiprows=1)
    test = np.loadtxt(os.path.join(args.dir, "test_unseen.csv"), delimiter=",", skiprows=1)
    x, y = train[:, :2], train[:, 2:]
    xt, yt = test[:, :2], test[:, 2:]
    base = peak_mb()
    t0, c0 = time.perf_counter(), time.process_time()
    preds, kernels = [], []
    for c in range(3):
        kernel = (
            ConstantKernel(1.0, (1e-3, 1e4)) * RBF(0.5, (0.05, 10.0))
            + ConstantKernel(1.0, (1e-4, 1e4))
            + WhiteKernel(0.01, (1e-8, 1e2))
        )
        mean = y[:, c].mean()
        gp = GaussianProcessRegressor(
            kernel=kernel, n_restarts_optimizer=args.restarts, random_state=0
        )
        gp.fit(x, y[:, c] - mean)
        preds.append(gp.predict(xt) + mean)
        kernels.append(str(gp.kernel_))
    fit_s, cpu_s = time.perf_counter() - t0, time.process_time() - c0
    mse = [float(np.mean((preds[c] - yt[:, c]) ** 2)) for c in range(3)]
    print(
        json.dumps(
            {
                "config": "sklearn-individual-2k",
                "n": int(len(x)),
                "restarts": args.restarts,
                "fit_s": round(fit_s, 2),
                "cpu_s": round(cpu_s, 2),
                "process_peak_mb": round(peak_mb(), 1),
                "peak_above_data_mb": round(peak_mb() - base, 1),
                "mse_unseen": [round(m, 3) for m in mse],
                "kernels": kernels,
            }
        )
    )


if __name__ == "__main__":
    main()
