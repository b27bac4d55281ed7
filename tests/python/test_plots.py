"""Figures: the axes hold the plotted series (line data equals the inputs), not just a file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import PolyCollection

from neuromech import plots
from neuromech import surrogate as sg
from neuromech.emg import PAPER_MUSCLES


def series(t, f, cols=("x", "z", "distance")) -> pd.DataFrame:
    return pd.DataFrame(
        {c: f(t) * (k + 1) for k, c in enumerate(cols)}, index=pd.Index(t, name="time")
    )


def make_trials(seed: int, n: int = 4):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2, 201)
    amps = rng.uniform(0.8, 1.2, n)
    trials = [series(t, lambda t, a=a: 0.02 * a * np.sin(3 * t)) for a in amps]
    sim = series(t, lambda t: 0.021 * np.sin(3 * t + 0.05))
    return t, sim, trials


def test_trial_mean_sd_equals_numpy() -> None:
    t, _, trials = make_trials(0)
    mean, sd = plots.trial_mean_sd(trials, t, ["x", "z"])
    stack = np.stack([tr[["x", "z"]].to_numpy() for tr in trials])
    np.testing.assert_allclose(mean, stack.mean(axis=0), rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(sd, stack.std(axis=0, ddof=1), rtol=1e-10, atol=1e-16)
    # A shorter trial contributes only where it has data.
    short = [trials[0], trials[1].iloc[:100]]
    m2, _ = plots.trial_mean_sd(short, t, ["x"])
    np.testing.assert_allclose(m2[150, 0], trials[0]["x"].iloc[150])


def test_com_displacement_figure_holds_series(tmp_path: Path) -> None:
    t, sim_a, trials_a = make_trials(1)
    _, sim_p, trials_p = make_trials(2)
    fig = plots.com_displacement_figure(
        {"anterior": sim_a, "posterior": sim_p}, {"anterior": trials_a, "posterior": trials_p}
    )
    axes = np.array(fig.axes).reshape(3, 2)
    for j, (sim, trials) in enumerate(((sim_a, trials_a), (sim_p, trials_p))):
        mean, sd = plots.trial_mean_sd(trials, t, list(sim.columns))
        for i, c in enumerate(sim.columns):
            ax = axes[i, j]
            lines = {ln.get_label(): ln for ln in ax.get_lines()}
            np.testing.assert_array_equal(lines["simulated"].get_xdata(), t)
            np.testing.assert_allclose(lines["simulated"].get_ydata(), 100 * sim[c].to_numpy())
            np.testing.assert_allclose(lines["trial mean"].get_ydata(), 100 * mean[:, i])
            (band,) = [p for p in ax.collections if isinstance(p, PolyCollection)]
            v = band.get_paths()[0].vertices
            assert v[:, 1].max() == pytest.approx(100 * np.max(mean[:, i] + sd[:, i]))
            assert v[:, 1].min() == pytest.approx(100 * np.min(mean[:, i] - sd[:, i]))
    assert axes[0, 0].get_title() == "anterior" and axes[0, 1].get_title() == "posterior"
    fig.savefig(tmp_path / "com.png", dpi=50)
    assert (tmp_path / "com.png").stat().st_size > 1000


def test_task_displacement_figure() -> None:
    t, sim, trials = make_trials(3)
    fig = plots.task_displacement_figure(
        {"swing foot": sim, "torso": sim * 0.5},
        {"swing foot": trials, "torso": trials},
        components=["x"],
    )
    assert len(fig.axes) == 2
    ln = {x.get_label(): x for x in fig.axes[1].get_lines()}["simulated"]
    np.testing.assert_allclose(ln.get_ydata(), 50 * sim["x"].to_numpy())
    with pytest.raises(ValueError, match="no trials"):
        plots.task_displacement_figure({"torso": sim}, {"swing foot": trials})


def test_surrogate_surface_figure_holds_points_and_surface() -> None:
    rng = np.random.default_rng(0)
    n = 300
    X, Y = 0.05 + 0.02 * rng.standard_normal(n), 0.01 * rng.standard_normal(n)
    trial = pd.DataFrame({"com_x": X, "com_z": Y})
    trial["torso_x"] = 0.1 + 2 * X - Y + 3 * X * Y + 0.001 * rng.standard_normal(n)
    trial["torso_y"] = 1.2 + X**2 + 0.001 * rng.standard_normal(n)
    s = sg.fit_surrogate(trial, outputs=["torso_x", "torso_y"], linear_outputs=["torso_y"])
    fig = plots.surrogate_surface_figure(s, trial, grid=11)
    assert len(fig.axes) == 2
    assert fig.axes[0].get_title() == f"torso_x  (R² = {s.r2[0]:.3f})"
    assert fig.axes[1].get_title() == f"torso_y  (linear, R² = {s.r2[1]:.3f})"
    for ax, o in zip(fig.axes, ["torso_x", "torso_y"]):
        (pts,) = ax.get_lines()
        xs, ys, zs = pts.get_data_3d()
        np.testing.assert_array_equal(xs, X)
        np.testing.assert_array_equal(ys, Y)
        np.testing.assert_array_equal(zs, trial[o].to_numpy())
        (surf,) = ax.collections
        # plot_surface colours each quad by the mean height of its four corners.
        Xg, Yg = np.meshgrid(
            np.linspace(X.min() - 0.05 * np.ptp(X), X.max() + 0.05 * np.ptp(X), 11),
            np.linspace(Y.min() - 0.05 * np.ptp(Y), Y.max() + 0.05 * np.ptp(Y), 11),
        )
        Z = s.evaluate(Xg, Yg)[..., s.outputs.index(o)]
        quad = (Z[:-1, :-1] + Z[1:, :-1] + Z[:-1, 1:] + Z[1:, 1:]) / 4
        np.testing.assert_allclose(
            np.sort(surf.get_array().ravel()), np.sort(quad.ravel()), rtol=1e-12
        )


def test_surrogate_domain_figure_holds_paths_and_distances() -> None:
    """The fitted path and the closed loop's (cm), the farthest point, and the distance (mm) over
    time; a direction without a domain is a ValueError naming it."""
    dom = sg.SurrogateDomain(np.array([[0.0, 0.0], [0.1, 0.0]]))  # 10 cm along x
    t = np.linspace(-0.5, 2.0, 26)
    tr = pd.DataFrame({"x": np.linspace(0.0, 0.1, 26), "z": 0.004 * np.sin(np.pi * t / 2.5)})
    tr["distance"] = dom.distance(tr.x, tr.z)
    tr.index = pd.Index(t, name="time")
    fig = plots.surrogate_domain_figure({"posterior": dom}, {"posterior": tr})
    top, bottom = np.array(fig.axes).reshape(2, 1)[:, 0]
    lines = {ln.get_label(): ln for ln in top.lines}
    np.testing.assert_allclose(lines["fitted samples"].get_xydata(), 100 * dom.path)
    np.testing.assert_allclose(lines["closed loop"].get_xdata(), 100 * tr.x)
    # The farthest point: |z| = 4 mm at t = 0.75 s (sin = 1), 1 cm of x along.
    k = int(np.argmax(np.abs(tr.z)))
    (far,) = [v for n, v in lines.items() if n.startswith("farthest")]
    assert far.get_label() == f"farthest: {1e3 * abs(tr.z.iloc[k]):.1f} mm"
    np.testing.assert_allclose(far.get_xydata(), [[100 * tr.x.iloc[k], 100 * tr.z.iloc[k]]])
    tt, y = bottom.lines[0].get_data()
    np.testing.assert_allclose(tt, t)
    np.testing.assert_allclose(y, 1e3 * np.abs(tr.z), atol=1e-12)
    with pytest.raises(ValueError, match="no surrogate domain for \\['anterior'\\]"):
        plots.surrogate_domain_figure({"anterior": None}, {"anterior": tr})


def test_activation_emg_figure_eight_muscles() -> None:
    t = np.linspace(0, 1, 101)
    model_muscles = sorted({m for ms in PAPER_MUSCLES.values() for m in ms})
    acts = pd.DataFrame(
        {m: 0.1 + 0.05 * k * np.sin(2 * np.pi * t) ** 2 for k, m in enumerate(model_muscles)},
        index=t,
    )
    te = np.linspace(0, 1, 2001)
    env = pd.DataFrame(
        {
            c: np.abs(np.sin(np.pi * te * (k + 1)))
            for k, c in enumerate(
                [
                    "gluteus_maximus",
                    "gluteus_medius",
                    "rectus_femoris",
                    "vastus_lateralis",
                    "vastus_medius",
                    "biceps_femoris",
                    "medial_hamstrings",
                    "gastrocnemius",
                ]
            )
        },
        index=te,
    )
    fig = plots.activation_emg_figure(acts, env)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == list(PAPER_MUSCLES)
    for ax, names in zip(axes, PAPER_MUSCLES.values()):
        act, emg_line = ax.get_lines()
        np.testing.assert_allclose(act.get_ydata(), acts[list(names)].mean(axis=1).to_numpy())
        col = emg_line.get_label()[5:-1]
        np.testing.assert_array_equal(emg_line.get_ydata(), env[col].to_numpy())
    assert {ax.get_title(): ax.get_lines()[1].get_label() for ax in axes}[
        "vastus medialis"
    ] == "EMG (vastus_medius)"
    with pytest.raises(ValueError, match="no activation column"):
        plots.activation_emg_figure(acts.drop(columns=["rect_fem_r"]), env)
