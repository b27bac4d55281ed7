#!/usr/bin/env python
"""Sweep benchmark: wall time of the same robustness cases (muscle-driven single-leg balance
closed loops on bodies varied by the default model's variation functions, 6 cm anterior, 2.5 s)
run serially, on a local process pool and on a local Dask cluster, and the speed-up over serial.

Usage::

    .venv/bin/python bench/bench_sweep.py [--cases N] [--workers W] [--repeats R] [--torques]

The cases are the first N of masses, inertias, right_to_left and upper_to_legs at -20, -10, +10
and +20%; the nominal trial, surrogate and reference trace are made once, outside the timings.
Each executor's table is checked to equal the serial one (same outputs to 1e-12), so the
speed-up is of the same work. Medians over R repeats; the pool and the cluster are started
inside the timing (what a user pays), and also timed without their start-up. Results go to
``bench/results/bench_sweep-*.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8, help="closed loops per sweep (default 8)")
    ap.add_argument("--workers", type=int, default=2, help="pool and cluster workers (default 2)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--torques", action="store_true", help="torque-driven loops (faster)")
    args = ap.parse_args()

    import distributed

    from neuromech import balance, experiment, reference_trials, robustness, sweep

    out = HERE / "results"
    out.mkdir(exist_ok=True)
    cfg = experiment.default_config(0.06)
    nominal = balance.single_leg_setup(balance.SUBJECT_1)
    with tempfile.TemporaryDirectory() as tmp:
        tr = reference_trials.generate_trial(
            tmp, "nominal", translation=0.06, seed=0, onset_range=(0.5, 0.5), config=cfg
        )
        q = reference_trials.read_trial(nominal.model, tr.kinematics)
    s, _ = experiment.fit_trial_surrogate(nominal.model, q)
    common = {
        "subject": balance.SUBJECT_1,
        "translation": 0.06,
        "onset": 0.5,
        "duration": 2.5,
        "config": cfg,
        "surrogate": s,
        "muscle_driven": not args.torques,
    }
    common["reference"] = robustness.com_trace("nominal", 0.0, **common)
    grid = sweep.one_at_a_time(
        {
            v: [-0.2, -0.1, 0.1, 0.2]
            for v in ("masses", "inertias", "right_to_left", "upper_to_legs")
        }
    )
    cases = grid[: args.cases]
    cols = ["com_rms_vs_nominal_m", "min_cop_margin_m", "end_time_s"]

    def run(executor) -> tuple[float, object]:
        t0 = time.perf_counter()
        table = sweep.run_sweep(
            robustness.closed_loop_case,
            cases,
            common=common,
            executor=executor,
            max_workers=args.workers,
            progress=None,
        )
        return time.perf_counter() - t0, table

    results: dict[str, list[float]] = {"serial": [], "process": [], "dask": [], "dask_warm": []}
    reference_table = None
    for k in range(args.repeats):
        dt, t_serial = run("serial")
        results["serial"].append(dt)
        reference_table = t_serial if reference_table is None else reference_table
        dt, t_pool = run("process")
        results["process"].append(dt)
        t0 = time.perf_counter()
        with (
            distributed.LocalCluster(
                n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            dt_warm, t_dask = run(client)
            results["dask"].append(time.perf_counter() - t0)
            results["dask_warm"].append(dt_warm)
        for name, t in (("process pool", t_pool), ("Dask", t_dask)):
            np.testing.assert_allclose(
                t[cols].to_numpy(float),
                reference_table[cols].to_numpy(float),
                rtol=1e-12,
                err_msg=f"the {name}'s table differs from the serial one",
            )
        print(
            f"repeat {k + 1}/{args.repeats}: serial {results['serial'][-1]:.1f} s, process pool "
            f"{results['process'][-1]:.1f} s, Dask {results['dask'][-1]:.1f} s "
            f"({results['dask_warm'][-1]:.1f} s without the cluster's start)",
            flush=True,
        )
    med = {k: float(np.median(v)) for k, v in results.items()}
    kind = "torque-driven" if args.torques else "muscle-driven"
    print(f"\n{len(cases)} {kind} closed loops of 2.5 s, {args.workers} workers, medians:")
    for k in ("serial", "process", "dask", "dask_warm"):
        print(f"  {k:10s} {med[k]:6.1f} s   speed-up over serial {med['serial'] / med[k]:.2f}")
    stamp = time.strftime("%Y%m%d-%H%M%S")
    (out / f"bench_sweep-{stamp}.json").write_text(
        json.dumps(
            {
                "cases": len(cases),
                "workers": args.workers,
                "kind": kind,
                "seconds": results,
                "medians": med,
                "machine": platform.platform(),
            },
            indent=2,
        )
        + "\n"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
