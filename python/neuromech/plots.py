"""Matplotlib figures of the balance study (Mansouri et al. 2017): each function returns a Figure.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot state, Agg canvas), so
they work headless; save them with ``fig.savefig(path)``. Time in seconds, positions in meters
(plotted in the given units), activations and normalised envelopes dimensionless.

- :func:`com_displacement_figure`: CoM displacement relative to the base of support, simulated vs
  trial mean +- SD, one column per perturbation direction, one row per component.
- :func:`task_displacement_figure`: the same layout for swing-foot and torso displacements.
- :func:`surrogate_surface_figure`: 3-D response surfaces of eq. 1 with the trial's points.
- :func:`surrogate_domain_figure`: the closed loop's CoM path over the fitted samples' CoM path,
  and its distance from it (how far the surfaces were extrapolated).
- :func:`robustness_figure`: a robustness sweep's outcomes against each body variation's level.
- :func:`activation_emg_figure`: simulated activations vs EMG envelopes of the eight measured muscles.
- :func:`emg_envelopes_figure`: every channel of an envelope table.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from . import emg as _emg
from .emg import PAPER_MUSCLES

__all__ = [
    "activation_emg_figure",
    "centre_of_pressure_figure",
    "com_displacement_figure",
    "emg_envelopes_figure",
    "mean_sd_figure",
    "robustness_figure",
    "surrogate_domain_figure",
    "surrogate_surface_figure",
    "task_displacement_figure",
    "trial_mean_sd",
]

#: Columns of the shared walking EMG (and usual spellings) for the paper's muscle labels.
#: The usual EMG channel spellings (moved to :data:`neuromech.emg.EMG_ALIASES`).
EMG_ALIASES = _emg.EMG_ALIASES


def trial_mean_sd(
    trials: Sequence[pd.DataFrame], t, columns: Sequence[str]
) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample SD (ddof=1) across trials at times ``t`` [s], per column: (len(t), len(columns)).

    Each trial is linearly interpolated onto ``t``; outside a trial's span it contributes nothing
    (NaN where fewer than one trial, SD NaN where fewer than two)."""
    t = np.asarray(t, dtype=float)
    if len(trials) == 0:
        raise ValueError("trial_mean_sd: no trials")
    stack = np.full((len(trials), t.size, len(columns)), np.nan)
    for i, tr in enumerate(trials):
        missing = [c for c in columns if c not in tr.columns]
        if missing:
            raise ValueError(f"trial {i} lacks columns {missing}")
        ti = np.asarray(tr.index, dtype=float)
        inside = (t >= ti[0]) & (t <= ti[-1])
        for j, c in enumerate(columns):
            stack[i, inside, j] = np.interp(t[inside], ti, tr[c].to_numpy(float))
    count = np.sum(np.isfinite(stack), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        total = np.nansum(stack, axis=0)
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        dev = np.nansum((stack - mean) ** 2, axis=0)
        sd = np.where(count > 1, np.sqrt(dev / np.maximum(count - 1, 1)), np.nan)
    return mean, sd


def mean_sd_figure(
    simulated: Mapping[str, pd.DataFrame],
    trials: Mapping[str, Sequence[pd.DataFrame]],
    *,
    components: Sequence[str] | None = None,
    scale: float = 1.0,
    unit: str = "m",
    title: str = "",
) -> Figure:
    """Grid: one column per key of ``simulated``, one row per component (column name).

    Each panel: the simulated series (line labelled ``simulated``), the trial mean (line ``trial
    mean``) and a band mean +- SD (``trial mean ± SD``), all multiplied by ``scale`` (e.g. 100 for
    cm; then ``unit="cm"``). Keys of ``trials`` must match those of ``simulated``.
    """
    keys = list(simulated)
    if not keys:
        raise ValueError("mean_sd_figure: nothing to plot")
    comps = list(components or simulated[keys[0]].columns)
    fig = Figure(figsize=(4.0 * len(keys), 2.6 * len(comps)), layout="constrained")
    axes = fig.subplots(len(comps), len(keys), sharex="col", squeeze=False)
    for j, k in enumerate(keys):
        sim = simulated[k]
        if k not in trials:
            raise ValueError(f"mean_sd_figure: no trials for '{k}'")
        missing = [c for c in comps if c not in sim.columns]
        if missing:
            raise ValueError(f"mean_sd_figure: simulated '{k}' lacks columns {missing}")
        t = np.asarray(sim.index, dtype=float)
        mean, sd = trial_mean_sd(trials[k], t, comps)
        for i, c in enumerate(comps):
            ax = axes[i, j]
            ax.fill_between(
                t,
                scale * (mean[:, i] - sd[:, i]),
                scale * (mean[:, i] + sd[:, i]),
                color="0.8",
                label="trial mean ± SD",
            )
            ax.plot(t, scale * mean[:, i], color="0.3", lw=1.2, label="trial mean")
            ax.plot(t, scale * sim[c].to_numpy(float), color="C3", lw=1.5, label="simulated")
            ax.set_ylabel(f"{c} [{unit}]")
            if i == 0:
                ax.set_title(str(k))
            if i == len(comps) - 1:
                ax.set_xlabel("time [s]")
    axes[0, 0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def com_displacement_figure(
    simulated: Mapping[str, pd.DataFrame],
    trials: Mapping[str, Sequence[pd.DataFrame]],
    *,
    components: Sequence[str] | None = None,
    scale: float = 100.0,
    unit: str = "cm",
) -> Figure:
    """CoM displacement relative to the base of support, simulated vs trial mean ± SD.

    ``simulated[direction]`` (e.g. ``"anterior"``, ``"posterior"``): time x components (e.g.
    ``x``, ``z`` and ``distance``) [m]; ``trials[direction]``: the subject's other trials, same
    columns. Plotted in cm by default."""
    return mean_sd_figure(
        simulated,
        trials,
        components=components,
        scale=scale,
        unit=unit,
        title="CoM displacement relative to the base of support",
    )


def centre_of_pressure_figure(cop: Mapping[str, pd.DataFrame], *, scale: float = 100.0) -> Figure:
    """The support foot's centre of pressure relative to its support points' centroid, per
    direction (columns) and axis (rows: x anterior, z right): where the controller's solution
    puts it (``demand``), where the spheres press (``measured``), and the points' extent (shaded).
    ``cop[direction]``: :func:`neuromech.balance.centre_of_pressure` (time, e.g. from the onset
    [s]; [m]); plotted in cm by default."""
    dirs = list(cop)
    fig = Figure(figsize=(5.0 * len(dirs), 5.6), layout="constrained")
    axes = fig.subplots(2, len(dirs), sharex="col", squeeze=False)
    for j, d in enumerate(dirs):
        c = cop[d]
        t = np.asarray(c.index, dtype=float)
        for i, (a, label) in enumerate((("x", "anterior"), ("z", "right"))):
            ax = axes[i, j]
            ax.fill_between(
                t, scale * c[f"lo_{a}"], scale * c[f"hi_{a}"], color="0.9", label="support points"
            )
            ax.plot(t, scale * c[f"measured_{a}"], color="C0", label="measured")
            ax.plot(t, scale * c[f"demand_{a}"], color="C3", ls="--", label="demand")
            ax.set_ylabel(f"{a} ({label}) [cm]" if scale == 100.0 else f"{a} ({label})")
            if i == 0:
                ax.set_title(d)
            if i == 1:
                ax.set_xlabel("time [s]")
            ax.legend(fontsize=8, loc="best")
    fig.suptitle("Centre of pressure relative to the support foot's points")
    return fig


def task_displacement_figure(
    simulated: Mapping[str, pd.DataFrame],
    trials: Mapping[str, Sequence[pd.DataFrame]],
    *,
    components: Sequence[str] | None = None,
    scale: float = 100.0,
    unit: str = "cm",
) -> Figure:
    """Swing-foot and torso displacements (keys e.g. ``"swing foot"``, ``"torso"``) vs trials."""
    return mean_sd_figure(
        simulated, trials, components=components, scale=scale, unit=unit, title="Task displacements"
    )


def surrogate_surface_figure(
    surrogate, trial: pd.DataFrame, *, outputs: Sequence[str] | None = None, grid: int = 25
) -> Figure:
    """3-D response surfaces of eq. 1 over the CoM projection, with the trial's samples as points.

    One panel per output (default all). The surface is evaluated on a ``grid`` x ``grid`` mesh over
    the trial's input range (5 % margin) and coloured by height; the points are the trial's
    (X, Y, output) samples (a Line3D with markers only); the title gives R^2 and says "linear" for
    an output fitted by the linear terms only."""
    outs = list(outputs or surrogate.outputs)
    unknown = [o for o in outs if o not in surrogate.outputs]
    if unknown:
        raise ValueError(f"surrogate_surface_figure: outputs {unknown} are not in the surrogate")
    xn, yn = surrogate.inputs
    X, Y = trial[xn].to_numpy(float), trial[yn].to_numpy(float)
    px, py = 0.05 * np.ptp(X), 0.05 * np.ptp(Y)
    Xg, Yg = np.meshgrid(
        np.linspace(X.min() - px, X.max() + px, grid), np.linspace(Y.min() - py, Y.max() + py, grid)
    )
    Zg = surrogate.evaluate(Xg, Yg)
    ncol = min(3, len(outs))
    nrow = int(np.ceil(len(outs) / ncol))
    fig = Figure(figsize=(4.2 * ncol, 3.8 * nrow), layout="constrained")
    for k, o in enumerate(outs):
        ax = fig.add_subplot(nrow, ncol, k + 1, projection="3d")
        i = surrogate.outputs.index(o)
        ax.plot_surface(Xg, Yg, Zg[..., i], cmap="viridis", alpha=0.7, linewidth=0)
        ax.plot(X, Y, trial[o].to_numpy(float), "k.", ms=2, ls="", label="trial")
        ax.set_xlabel(f"{xn} [m]")
        ax.set_ylabel(f"{yn} [m]")
        ax.set_zlabel(f"{o} [m]")
        linear = "linear, " if o in surrogate.linear_outputs else ""
        ax.set_title(f"{o}  ({linear}R² = {surrogate.r2[i]:.3f})")
    return fig


def surrogate_domain_figure(
    domains: Mapping, traces: Mapping[str, pd.DataFrame], *, scale: float = 100.0
) -> Figure:
    """Where the closed loop took the surrogates' input, per direction (columns).

    Top: the CoM ground projection of the closed loop (``traces[d]``: ``x`` anterior, ``z`` right
    [m]) over the path of the samples the surrogates were fitted on (``domains[d]``: a
    :class:`neuromech.surrogate.SurrogateDomain`), equal axes, plotted in cm by default, with the
    point farthest from the path marked. Bottom: that distance (``traces[d]["distance"]`` [m],
    plotted in mm) against the trace's index (time, e.g. from the onset [s])."""
    dirs = list(traces)
    missing = [d for d in dirs if d not in domains or domains[d] is None]
    if missing:
        raise ValueError(f"surrogate_domain_figure: no surrogate domain for {missing}")
    fig = Figure(figsize=(5.0 * len(dirs), 7.0), layout="constrained")
    axes = fig.subplots(2, len(dirs), squeeze=False)
    unit = "cm" if scale == 100.0 else f"x{scale:g} m"
    for j, d in enumerate(dirs):
        tr, path = traces[d], np.asarray(domains[d].path, dtype=float)
        t = np.asarray(tr.index, dtype=float)
        dist = tr["distance"].to_numpy(float)
        k = int(np.nanargmax(dist))
        ax = axes[0, j]
        ax.plot(scale * path[:, 0], scale * path[:, 1], color="k", lw=2.5, label="fitted samples")
        ax.plot(scale * tr["x"], scale * tr["z"], color="C3", lw=1.0, label="closed loop")
        ax.plot(
            scale * tr["x"].iloc[k],
            scale * tr["z"].iloc[k],
            "o",
            mfc="none",
            color="C3",
            label=f"farthest: {1e3 * dist[k]:.1f} mm",
        )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"CoM x (anterior) [{unit}]")
        ax.set_ylabel(f"CoM z (right) [{unit}]")
        ax.set_title(d)
        ax.legend(fontsize=8, loc="best")
        ax = axes[1, j]
        ax.plot(t, 1e3 * dist, color="C3", label="closed loop")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("distance from the fitted path [mm]")
        ax.legend(fontsize=8, loc="best")
    fig.suptitle("The surrogates' input: closed-loop CoM vs the fitted samples' CoM path")
    return fig


def robustness_figure(table: pd.DataFrame) -> Figure:
    """A robustness sweep (:func:`neuromech.robustness.run_robustness`'s table) against each
    variation's level [%]: the CoM's RMS distance from the nominal body's (relative to the
    support foot, mm) and the smallest margin of the demanded CoP inside the foot (cm). One line
    per variation through its completed runs and the nominal row (level 0); runs that did not
    complete are crosses at the panel's top (their figures describe a fall), cases that did not
    run (``status`` "failed", e.g. no single-leg pose) ticks at its foot."""
    cols = ("parameter", "level", "status", "completed", "com_rms_vs_nominal_m", "min_cop_margin_m")
    missing = [c for c in cols if c not in table.columns]
    if missing:
        raise ValueError(f"robustness_figure: the table lacks columns {missing}")
    fig = Figure(figsize=(11.0, 4.6), layout="constrained")
    axes = fig.subplots(1, 2)
    nominal = table[table.parameter == "nominal"]
    varied = table[table.parameter != "nominal"]
    panels = (
        ("com_rms_vs_nominal_m", 1e3, "CoM RMS distance from the nominal body's [mm]"),
        ("min_cop_margin_m", 1e2, "smallest demanded-CoP margin inside the foot [cm]"),
    )
    for ax, (col, scale, title) in zip(axes, panels):
        for k, (name, g) in enumerate(varied.groupby("parameter", sort=False)):
            ran = pd.concat([nominal, g[g.status == "ok"]]).sort_values("level")
            done = ran[ran.completed.eq(True)]
            x, y = 100.0 * done.level.to_numpy(float), scale * done[col].to_numpy(float)
            ax.plot(x, y, color=f"C{k}", lw=1.0, label=name)
            ax.plot(x, y, "o", color=f"C{k}", ms=4, label=f"{name} (completed)")
            edge = ax.get_xaxis_transform()  # x in data, y in axes fraction
            fell = 100.0 * ran.level[~ran.completed.eq(True)].to_numpy(float)
            ax.plot(fell, np.full(fell.size, 0.97), "x", color=f"C{k}", ms=7, mew=2,
                    transform=edge, label=f"{name} (not completed)")  # fmt: skip
            lost = 100.0 * g.level[g.status != "ok"].to_numpy(float)
            ax.plot(lost, np.full(lost.size, 0.02), "|", color=f"C{k}", ms=12, mew=2,
                    transform=edge, label=f"{name} (no run)")  # fmt: skip
        ax.set_xlabel("variation [%]")
        ax.set_title(title)
    handles = [h for h in axes[0].lines if not h.get_label().endswith(")")]
    axes[0].legend(handles=handles, fontsize=7, loc="best")
    own = {"nominal": "the nominal model", "varied": "each body's own model"}
    models = sorted(own.get(m, str(m)) for m in table.get("controller_model", pd.Series()).unique())
    on = f", the controller on {' and '.join(models)}" if models else ""
    fig.suptitle(f"Nominal surrogates on varied bodies{on} (x: did not complete; |: did not run)")
    return fig


def _activation(acts: pd.DataFrame, names: Sequence[str]) -> pd.Series | None:
    cols = [n for n in names if n in acts.columns]
    return acts[cols].mean(axis=1) if cols else None


def activation_emg_figure(
    activations: pd.DataFrame,
    envelopes: pd.DataFrame | None = None,
    *,
    muscles: Mapping[str, Sequence[str]] | None = None,
    emg_columns: Mapping[str, str] | None = None,
) -> Figure:
    """Simulated activations vs EMG envelopes, one panel per muscle (default: the paper's eight).

    ``activations``: time x model muscles (e.g. gait2392 ``glut_max1_r``...), in [0, 1]; a muscle
    represented by several model muscles is their mean (:data:`neuromech.emg.PAPER_MUSCLES`).
    ``envelopes``: time x EMG channels (normalised envelopes, :func:`neuromech.emg.process_emg`);
    channels are found by ``emg_columns`` or the usual spellings. Panels without EMG show only the
    activation. Raises ValueError if a muscle has none of its model muscles."""
    muscles = dict(muscles or PAPER_MUSCLES)
    fig = Figure(figsize=(9, 2.0 * int(np.ceil(len(muscles) / 2))), layout="constrained")
    axes = fig.subplots(int(np.ceil(len(muscles) / 2)), 2, sharex=True, squeeze=False).ravel()
    for ax in axes[len(muscles) :]:
        ax.set_visible(False)
    for ax, (label, names) in zip(axes, muscles.items()):
        a = _activation(activations, names)
        if a is None:
            raise ValueError(
                f"activation_emg_figure: no activation column for '{label}' (looked for {list(names)})"
            )
        ax.plot(np.asarray(a.index, float), a.to_numpy(float), color="C0", label="activation")
        if envelopes is not None:
            col = (emg_columns or {}).get(label) or _emg.find_channel(envelopes.columns, label)
            if col is not None:
                ax.plot(
                    np.asarray(envelopes.index, float),
                    envelopes[col].to_numpy(float),
                    color="0.4",
                    ls="--",
                    label=f"EMG ({col})",
                )
        ax.set_title(label)
        ax.set_ylim(bottom=0)
        ax.legend(loc="upper right", fontsize="x-small")
    for ax in axes[-2:]:
        ax.set_xlabel("time [s]")
    return fig


def emg_envelopes_figure(envelopes: pd.DataFrame, *, title: str = "EMG linear envelopes") -> Figure:
    """One panel per channel of an envelope table (time index)."""
    n = envelopes.shape[1]
    if n == 0:
        raise ValueError("emg_envelopes_figure: no channels")
    fig = Figure(figsize=(7, 1.3 * n + 0.6), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    t = np.asarray(envelopes.index, dtype=float)
    for ax, c in zip(axes, envelopes.columns):
        ax.plot(t, envelopes[c].to_numpy(float), lw=1.0)
        ax.set_ylabel(str(c), rotation=0, ha="right", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig
