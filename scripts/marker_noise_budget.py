#!/usr/bin/env python
"""How far independent marker noise can push Table I while Table II stays in the paper's range.

The validation of Mansouri et al. 2017 reports joint-angle errors of 0.7-3.0 deg (Table I) with
position errors of 0.4-0.95 mm (Table II) for noisy markers through inverse kinematics. This
script measures, on the default model's closed loop, the error variance that each independent
unit noise source adds to every Table I coordinate and Table II position (for small noise the
variances of independent sources add), then solves a linear programme: the largest smallest
joint-angle RMS over all nonnegative mixtures of the sources with every position RMS at or below
a cap. Sources: for each body, a rigid rotation of its marker cluster about its centroid about
each ground axis (1 deg RMS) and a common translation along each axis (1 mm RMS), 2 Hz
band-limited as in :mod:`neuromech.markers`, plus white noise per marker (1 mm).

Usage (about 20 s; 30 s with --check)::

    .venv/bin/python scripts/marker_noise_budget.py [--cap-mm 0.85] [--seeds 3] [--per-axis]
        [--max-amplitude 5] [--check]

Measured (subject 1, 6 cm, 2.5 s muscle-driven closed loop, 3 seeds), the largest smallest
joint-angle RMS with every 3-D position <= 0.85 mm: 0.48 deg (0.54 at 0.95 mm; 0.66 with the cap
per axis). That optimum leans on a 39 deg rotation of the two knee markers about the vertical,
outside the small-noise range where the variances add; with every source at most 5 deg or 5 mm
(``--max-amplitude 5``) it is 0.43 deg (0.48 at 0.95 mm, 0.57 per axis). ``--check`` draws the
optimal mixture itself through IK (6 seeds): 0.40 deg (no limit) and 0.35 deg (limit 5) on the
smallest coordinate, every position under the cap. So the paper's two tables at once are out of
reach with this marker set.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import linprog

from neuromech import balance, experiment, io, tables, tools
from neuromech import markers as mk


def closed_loop_q(model, folder: Path) -> pd.DataFrame:
    """The experiment's anterior closed loop (short run), coordinates in model units."""
    res = experiment.run_balance_experiment(
        folder,
        directions=["anterior"],
        n_trials=2,
        figures=False,
        validate=False,
        priority_orders=False,
        progress=None,
    )
    return res.q["anterior"][list(model.coordinate_names)]


def unit_sources(model):
    """(body, kind, axis) of every unit source, and a function drawing its displacement."""
    names = list(model.marker_names)
    bodies = {m.name: m.body for m in model.spec.markers}
    unit = mk.SkinArtifactModel()
    sources = [
        (b, k, a) for b in sorted(set(bodies.values())) for k in ("rot", "trans") for a in range(3)
    ]
    sources.append(("every marker", "white", -1))

    def draw(src, xyz, fs, rng):
        b, kind, ax = src
        n = len(xyz)
        dn = np.zeros_like(xyz)
        if kind == "white":
            return 0.001 * rng.standard_normal(xyz.shape)
        idx = [j for j, m in enumerate(names) if bodies[m] == b]
        s = mk._unit_lowpass_noise(rng, n, (), fs, unit)
        if kind == "trans":
            dn[:, idx, ax] = 0.001 * s[:, None]
        else:
            th = np.zeros((n, 3))
            th[:, ax] = np.radians(1.0) * s
            d = xyz[:, idx] - xyz[:, idx].mean(axis=1, keepdims=True)
            dn[:, idx] = np.einsum("tij,tmj->tmi", mk._rotation_matrices(th), d) - d
        return dn

    return names, sources, draw


def _label(src) -> str:
    b, kind, ax = src
    return f"{b} {kind} {'xyz'[ax] if ax >= 0 else ''}".strip()


class _Errors:
    """Tables I and II of marker sets along the simulated motion ``q``: the virtual markers
    (``xyz``, frames x markers x 3), and errors() of a noisy copy through .trc and IK."""

    def __init__(self, model, q: pd.DataFrame, folder: Path):
        self.model, self.q, self.path = model, q, folder / "noisy.trc"
        names = list(model.marker_names)
        self.rot = [n for n, r in zip(model.coordinate_names, model.coordinate_is_rotational) if r]
        self.ref = tables.task_positions(model, q, experiment.TABLE_II_POINTS)
        self.virtual = mk.virtual_markers(model, q)
        self.cols = pd.MultiIndex.from_product([names, list("xyz")], names=["marker", "axis"])
        v = self.virtual
        self.xyz = v[self.cols].to_numpy().reshape(len(v), len(names), 3)
        self.fs = 1.0 / np.mean(np.diff(v.index.to_numpy()))

    def errors(self, noisy: np.ndarray) -> pd.Series:
        """RMS per rotational coordinate [deg] and per task position ``task:3-D``, ``task:x``..
        [mm] of the noisy markers (frames x markers x 3) after IK."""
        v = self.virtual
        df = pd.DataFrame(noisy.reshape(len(v), -1), index=v.index, columns=self.cols)
        io.write_trc(df, self.path, units="mm")
        ik = tools.run_inverse_kinematics(self.model, self.path)[0]
        t1 = tables.joint_angle_rms_table(self.q, {"n": ik}, coordinates=self.rot)["n"]
        pos = tables.task_positions(self.model, ik, experiment.TABLE_II_POINTS)
        t2 = tables.position_rms_table(self.ref, {"n": pos}, per_axis=True)["n"].stack() * 1e3
        t2.index = [f"{a}:{c}" for a, c in t2.index]
        return pd.concat([t1, t2])


def budget(model, q: pd.DataFrame, seeds: int, folder: Path) -> pd.DataFrame:
    """Error variance [deg^2 or mm^2] per unit source (columns) and error (rows)."""
    _, sources, draw = unit_sources(model)
    e = _Errors(model, q, folder)
    out = {}
    for k, src in enumerate(sources):
        rows = [
            e.errors(e.xyz + draw(src, e.xyz, e.fs, np.random.default_rng(seed))) ** 2
            for seed in range(seeds)
        ]
        out[_label(src)] = pd.concat(rows, axis=1).mean(axis=1)
        print(f"  source {k + 1}/{len(sources)}", end="\r", flush=True)
    print()
    return pd.DataFrame(out)


def realize(model, q: pd.DataFrame, amplitudes: pd.Series, seeds: int, folder: Path):
    """Tables I and II (deg, mm; as budget's rows) of the mixture itself: every source drawn
    independently at its amplitude, summed, through .trc and IK; the mean over seeds of the
    squared errors, rooted."""
    _, sources, draw = unit_sources(model)
    by_label = {_label(src): src for src in sources}
    e = _Errors(model, q, folder)
    rows = []
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        noisy = e.xyz.copy()
        for name, a in amplitudes.items():
            if a > 0:
                noisy += a * draw(by_label[name], e.xyz, e.fs, rng)
        rows.append(e.errors(noisy) ** 2)
    return np.sqrt(pd.concat(rows, axis=1).mean(axis=1))


def best_mixture(
    A: pd.DataFrame,
    cap_mm: float,
    per_axis: bool,
    angle_cap: float = 3.0,
    max_amplitude: float | None = None,
):
    """Max over mixtures x >= 0 of min_angle (A x), with positions <= cap and angles <= angle_cap;
    ``max_amplitude``: each source's RMS at most that many units (keeps the mixture in the
    small-noise range where the variances add)."""
    pos = [i for i in A.index if ":" in i and (not i.endswith("3-D")) == per_axis]
    ang = [i for i in A.index if ":" not in i]
    n = A.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    ub, b = [], []
    for i in ang:
        ub += [np.r_[-A.loc[i].to_numpy(), 1.0], np.r_[A.loc[i].to_numpy(), 0.0]]
        b += [0.0, angle_cap**2]
    for i in pos:
        ub.append(np.r_[A.loc[i].to_numpy(), 0.0])
        b.append(cap_mm**2)
    top = None if max_amplitude is None else max_amplitude**2
    r = linprog(c, A_ub=np.array(ub), b_ub=np.array(b), bounds=[(0, top)] * n + [(0, None)])
    if not r.success:
        raise RuntimeError(f"linear programme failed: {r.message}")
    x = r.x[:-1]
    return (
        float(np.sqrt(r.x[-1])),
        pd.Series(np.sqrt(x), index=A.columns),
        pd.Series(np.sqrt(A.to_numpy() @ x), index=A.index),
    )


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--cap-mm", type=float, default=0.85, help="Table II cap [mm] (default 0.85)")
    p.add_argument("--seeds", type=int, default=3, help="noise draws per source (default 3)")
    p.add_argument(
        "--per-axis", action="store_true", help="cap each position axis, not the 3-D RMS"
    )
    p.add_argument(
        "--max-amplitude",
        type=float,
        default=None,
        help="largest RMS of each source, in its units (deg or mm; default: no limit)",
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="also draw the optimal mixture itself through IK and print its Tables I and II",
    )
    args = p.parse_args()
    model = balance.single_leg_setup(balance.SUBJECT_1).model
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print("closed loop ...", flush=True)
        q = closed_loop_q(model, folder / "run")
        print("unit sources through IK ...", flush=True)
        A = budget(model, q, args.seeds, folder)
        best, amp, err = best_mixture(
            A, args.cap_mm, args.per_axis, max_amplitude=args.max_amplitude
        )
        print(
            f"largest smallest joint-angle RMS with positions <= {args.cap_mm} mm: {best:.3f} deg"
        )
        print(
            "mixture (RMS per unit source):", {k: round(v, 2) for k, v in amp.items() if v > 1e-3}
        )
        print("errors [deg | mm]:", err.round(2).to_dict())
        big = amp[amp > 5.0]
        if len(big):
            print(
                f"(sources above 5 units: {dict(big.round(1))}: outside the small-noise range where "
                "the variances add; --max-amplitude 5 keeps the mixture inside it)"
            )
        if args.check:
            real = realize(model, q, amp, 6, folder)
            ang = real[[i for i in real.index if ":" not in i]]
            print(
                f"the mixture drawn (6 seeds): joint angles {ang.min():.3f}-{ang.max():.3f} deg, "
                "positions "
                + ", ".join(f"{k} {real[f'{k}:3-D']:.2f}" for k in experiment.TABLE_II_POINTS)
                + " mm"
            )


if __name__ == "__main__":
    main()
