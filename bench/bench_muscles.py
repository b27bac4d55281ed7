"""Benchmark: muscles and muscle-driven forward simulation, neuromech beside OpenSim in the same run
(OpenSim in a subprocess through tests/python/opensim_oracle.py: it bundles its own Simbody).

    .venv/bin/python bench/bench_muscles.py [--repeats 5] [--t-final 1.0]

1. gait2392 (92 Thelen2003Muscle, 23 coordinates) at one state (OpenSim's state: a pose, activation
   0.2, fibers at equilibrium): all muscle lengths, the 92 x 23 moment-arm matrix and the tendon
   forces. neuromech: ``MuscleDrivenModel.compute_muscles`` (one call from Python; moment arms by
   the PathSet, forces by the muscle models at the state's fiber lengths). OpenSim: set q,
   realizeDynamics, ``getLength``, ``computeMomentArm`` per coordinate, ``getTendonForce`` (Python
   calls into OpenSim's C++).
2. 1 s of forward simulation: arm26 from ``arm26_InitialStates.sto`` driven by
   ``arm26_StaticOptimization_controls.xml``; gait10dof18musc from a pose with muscles at
   equilibrium driven by constant excitations 0.2 (it falls: no contact). Both at integrator
   accuracy 1e-5 (ForwardTool's default), from the same initial state: neuromech's ``run_forward``
   (Dormand-Prince 5(4), states recorded every 0.01 s; includes compiling the muscles and reading
   the controls) vs the wall time of OpenSim's ``ForwardTool.run()`` (RungeKuttaMerson; includes
   its own set-up and writing its result files). Step counts are printed beside the times.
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
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
DATA = Path(os.environ.get("NEUROMECH_SHARED_DATA", ROOT.parent / "shared" / "data")) / "opensim"

from opensim_oracle import run_forward_oracle, run_muscle_timing_oracle  # noqa: E402

import neuromech as nm  # noqa: E402
from neuromech.tools import run_forward  # noqa: E402

POSE = {"hip_flexion_r": 0.3, "knee_angle_r": -0.4, "hip_flexion_l": -0.1, "ankle_angle_l": 0.1}


def _median_time(f, repeats: int, inner: int = 1) -> float:
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(inner):
            f()
        ts.append((time.perf_counter() - t) / inner)
    return float(np.median(ts))


def bench_gait2392(repeats: int) -> None:
    path = DATA / "gait2392" / "gait2392_thelen2003muscle.osim"
    pose = {
        "hip_flexion_r": 0.4,
        "knee_angle_r": -0.6,
        "ankle_angle_r": 0.1,
        "hip_adduction_l": 0.1,
    }
    osim = run_muscle_timing_oracle({"model": str(path), "coordinates": pose, "repeats": repeats})
    model = nm.load_model(path)
    mdm = nm.MuscleDrivenModel(model)
    values = dict(zip(osim["state_labels"], osim["state_values"], strict=True))
    x = np.array([values[n] for n in mdm.state_names])
    e = np.full(mdm.num_muscles, 0.2)
    forces = mdm.compute_muscles(x, e)
    cols = [model.coordinate_index(c) for c in osim["coordinate_names"]]
    dl = np.abs(mdm.lengths() - osim["lengths"]).max()
    dr = np.abs(mdm.moment_arms()[:, cols] - osim["moment_arms"]).max()
    df = np.abs(forces - osim["tendon_forces"]).max()
    ours = _median_time(lambda: mdm.compute_muscles(x, e), repeats, inner=200)
    theirs = float(np.median(osim["wall_s"]))
    print(
        f"gait2392 92 muscles, lengths + {mdm.num_muscles}x{model.nu} moment arms + forces at one state: "
        f"neuromech {ours * 1e6:.1f} us, OpenSim {theirs * 1e3:.2f} ms, ratio {theirs / ours:.0f}x "
        f"(max |diff| length {dl:.1e} m, moment arm {dr:.1e} m, tendon force {df:.1e} N)"
    )


def _forward_pair(
    name: str, model_path: Path, controls: Path, t_final: float, repeats: int, **kw
) -> None:
    req = {
        "model": str(model_path),
        "controls": str(controls),
        "t_final": t_final,
        "accuracy": 1e-5,
    }
    req.update(kw.pop("oracle", {}))
    osim = run_forward_oracle({**req, "repeats": repeats})
    ref = pd.DataFrame(osim["data"], columns=list(osim["labels"]), index=osim["time"])
    x0 = ref.iloc[[0]]  # the same initial state for both (OpenSim's, after any equilibrium)
    model = nm.load_model(model_path)
    out = {}

    def run():
        out["df"] = run_forward(
            model, controls, x0, t_final=t_final, report_interval=0.01, accuracy=1e-5, max_step=1.0
        )

    ours = _median_time(run, repeats)
    theirs = float(np.median(osim["wall_s"]))
    df = out["df"]
    common = [c for c in df.columns if c.endswith("/value")]
    at = ref.index.to_numpy()
    dq = max(abs(np.interp(t_final, at, ref[c].to_numpy()) - df[c].iloc[-1]) for c in common)
    print(
        f"{name} {t_final:g} s forward: neuromech {ours * 1e3:.1f} ms "
        f"({df.attrs['integrator']['accepted']} steps), OpenSim {theirs * 1e3:.1f} ms "
        f"({len(ref) - 1} steps), ratio {theirs / ours:.1f}x (final |q diff| max {dq:.1e})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--t-final", type=float, default=1.0)
    a = ap.parse_args()
    print(
        f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}, medians of {a.repeats}"
    )
    bench_gait2392(a.repeats)
    arm = DATA / "arm26"
    states = nm.io.read_storage(arm / "arm26_InitialStates.sto")
    with tempfile.TemporaryDirectory() as tmp:
        # OpenSim's oracle takes 4.x state names: write the 3.x initial states under them.
        mdm = nm.MuscleDrivenModel(nm.load_model(arm / "arm26_v40000.osim"))
        renamed = states.rename(
            columns=dict(zip(mdm.legacy_state_names, mdm.state_names, strict=True))
        )
        sto = Path(tmp) / "arm26_initial_states_4x.sto"
        nm.io.write_storage(renamed, sto, in_degrees=False)
        _forward_pair(
            "arm26",
            arm / "arm26_v40000.osim",
            arm / "arm26_StaticOptimization_controls.xml",
            a.t_final,
            a.repeats,
            oracle={"initial_states": str(sto)},
        )
        g = DATA / "gait10dof18musc" / "subject01.osim"
        names = list(nm.MuscleDrivenModel(nm.load_model(g)).muscle_names)
        ctl = Path(tmp) / "constant_controls.xml"
        body = "".join(
            f'<ControlLinear name="{n}.excitation"><x_nodes><ControlLinearNode><t>0</t><value>0.2</value>'
            "</ControlLinearNode></x_nodes></ControlLinear>"
            for n in names
        )
        ctl.write_text(f"<ControlSet><objects>{body}</objects></ControlSet>")
        _forward_pair(
            "gait10dof18musc",
            g,
            ctl,
            a.t_final,
            a.repeats,
            oracle={
                "coordinates": POSE,
                "activations": dict.fromkeys(names, 0.2),
                "equilibrate": True,
            },
        )


if __name__ == "__main__":
    main()
