"""Benchmark: inverse dynamics and static optimization per frame, neuromech beside OpenSim's tools
on the same files and frames in the same run (OpenSim in a subprocess: it bundles its own Simbody).

    .venv/bin/python bench/bench_tools.py [--trial gait2392|gait10dof18musc] [--repeats 5]

Static optimization with muscle physiology (OpenSim's default; --no-physiology: force =
activation x max isometric force) on both sides; both tools solve the same problem (checked:
activations agree). neuromech's SO is reported twice: the whole tool call per frame, and the C++
frame loop alone (inverse dynamics with external loads, 92 moment-arm rows, muscle forces,
actuator Jacobians, the QP, KKT check), which is the per-frame cost a controller pays.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from opensim_oracle import run_inverse_dynamics_tool, run_static_optimization_tool  # noqa: E402

DATA = Path(os.environ.get("NEUROMECH_SHARED_DATA", ROOT.parent / "shared" / "data")) / "opensim"

TRIALS = {
    "gait10dof18musc": dict(
        model="subject01.osim",
        coords="subject01_walk_IK.mot",
        loads="subject01_walk_grf.xml",
        actuators="gait10dof_Reserve_Actuators.xml",
        t0=0.5,
        t1=1.0,
    ),
    "gait2392": dict(
        model="subject01_simbody.osim",
        coords="subject01_walk1_ik.mot",
        loads="subject01_walk1_grf.xml",
        actuators="gait2392_SO_Residual_Actuators.xml",
        t0=0.6,
        t1=1.0,
    ),
}


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--trial", choices=sorted(TRIALS), default="gait2392")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--no-physiology", action="store_true", help="SO without muscle physiology")
    args = p.parse_args()
    from neuromech import io
    from neuromech.tools import read_actuators, run_inverse_dynamics, run_static_optimization

    tr = TRIALS[args.trial]
    folder = DATA / args.trial
    files = {k: str(folder / v) for k, v in tr.items() if isinstance(v, str)}
    print(
        f"neuromech tools benchmark: {args.trial} ({tr['model']}), frames {tr['t0']}..{tr['t1']} s, "
        f"6 Hz coordinate filter, external loads"
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    tmp = Path(tempfile.mkdtemp())
    ours_id, ours_so, ours_loop, ours_frames = [], [], [], []
    physiology = not args.no_physiology
    for _ in range(args.repeats):
        t = time.perf_counter()
        tau = run_inverse_dynamics(
            files["model"],
            files["coords"],
            external_loads=files["loads"],
            lowpass_hz=6.0,
            time_range=(tr["t0"], tr["t1"]),
        )
        ours_id.append(time.perf_counter() - t)
        t = time.perf_counter()
        act, _, rep = run_static_optimization(
            files["model"],
            files["coords"],
            external_loads=files["loads"],
            actuators=read_actuators(files["actuators"]),
            lowpass_hz=6.0,
            time_range=(tr["t0"], tr["t1"]),
            use_muscle_physiology=physiology,
        )
        ours_so.append(time.perf_counter() - t)
        ours_loop.append(rep.attrs["solve_seconds"])
        ours_frames.append(rep["solve_seconds"].to_numpy())
    n_id, n_so = len(tau), len(act)
    try:
        os_times = {
            "id_s": float(
                run_inverse_dynamics_tool(
                    files["model"],
                    files["coords"],
                    files["loads"],
                    6.0,
                    tr["t0"],
                    tr["t1"],
                    out_dir=tmp,
                    timeout=1800,
                )["wall_s"][0]
            ),
            "so_s": float(
                run_static_optimization_tool(
                    files["model"],
                    files["coords"],
                    tmp,
                    t0=tr["t0"],
                    t1=tr["t1"],
                    actuators=files["actuators"],
                    loads=files["loads"],
                    lowpass=6.0,
                    physiology=physiology,
                    timeout=1800,
                )["wall_s"][0]
            ),
        }
    except RuntimeError as e:
        print(e)
        return 1
    ref = io.read_storage(tmp / "so_StaticOptimization_activation.sto")
    common = [c for c in act.columns if c in ref.columns]
    n = min(len(ref), len(act))
    diff = np.abs(act[common].to_numpy()[:n] - ref[common].to_numpy()[:n]).max()
    print(
        f"\n{'tool':28s}{'frames':>8s}{'neuromech ms/frame':>22s}{'OpenSim ms/frame':>20s}{'ratio':>8s}"
    )
    for name, frames, ours, theirs in (
        ("inverse dynamics", n_id, ours_id, os_times["id_s"]),
        ("static optimization", n_so, ours_so, os_times["so_s"]),
        ("  SO C++ frame loop", n_so, ours_loop, os_times["so_s"]),
    ):
        o = 1e3 * float(np.median(ours)) / frames
        t = 1e3 * theirs / frames
        print(f"{name:28s}{frames:8d}{o:22.4f}{t:20.3f}{t / o:8.0f}")
    loop_us = 1e6 * np.array(ours_loop) / n_so
    frame_us = 1e6 * np.concatenate(ours_frames)
    print(
        f"SO frame, timed one by one: median {np.median(frame_us):.1f} us, first frames of the "
        f"runs (cold start) {np.median(frame_us[::n_so]):.1f} us, 90th percentile "
        f"{np.percentile(frame_us, 90):.1f} us over {frame_us.size} frames (goal <= 50 us)"
    )
    print(
        f"SO C++ frame loop per frame: median {np.median(loop_us):.1f} us, min {loop_us.min():.1f} us "
        f"over {args.repeats} runs (goal <= 50 us); OpenSim/neuromech at the min: "
        f"{1e6 * os_times['so_s'] / n_so / loop_us.min():.0f}x"
    )
    print(
        f"\nneuromech: median of {args.repeats} runs of the whole tool call (file reading, filtering, splines, "
        "per-frame solves) divided by frames; OpenSim: one run of its tool (InverseDynamicsTool; AnalyzeTool "
        "with StaticOptimization), wall time divided by frames, model loading excluded for ID, included in SO."
    )
    print(
        f"physiology {physiology}; max |activation difference| vs OpenSim on {n} frames: "
        f"{diff:.2e}; all frames optimal: "
        f"{bool((rep['status'] == 'optimal').all())}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
