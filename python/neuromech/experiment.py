"""The balance experiment of Mansouri et al. 2017 end to end (issue 9, items 4 and 5).

:func:`run_balance_experiment` does, per perturbation direction (anterior: the platform moves
6 cm forward, posterior: 6 cm back; trapezoidal, 0.4 m/s):

1. generates ``n_trials`` reference trials (:func:`neuromech.reference_trials.generate_trial`:
   randomized gains and onset, written as ``.trc`` / ``.mot``) under ``out_dir/trials``;
2. fits the eq. 1 surrogates of the swing foot and torso from the first trial (read back from
   its ``.mot``);
3. runs the task-level closed loop (:mod:`neuromech.balance`) with those surrogates, torque-driven
   or with static optimization of the 92 muscles at every control step (``muscles=True``), or
   muscle-driven (``muscle_driven=True``): the activations drive the 92 muscles (rigid tendons,
   activation = excitation; :data:`MUSCLE_DRIVEN`), whose forces, with the passive forces the
   optimization accounts for, move the model; the optimization takes the muscles' own forces,
   linearized at the last tick (``forward_forces``), so that the plant makes the torques asked;
   3b. runs it again under the 4 priority orders of the three tasks whose primary task is not
   the CoM (``priority_orders=True``; the paper's swap made its model fall; at 6 cm the tasks
   are compatible and every order gives the default run, within 3.4e-8 m; at 10 and 12 cm
   three of the four fall; table ``priority_orders``);
4. compares it with the other trials (mean +- SD, aligned at the perturbation onset): CoM
   displacement relative to the base of support (the right calcaneus origin, which rides the
   platform) with the RMS and maximum of its ground-plane Euclidean distance from the start; the
   swing-foot (left calcaneus) and torso displacements relative to the base of support (RMS of the
   3-D distance to the trial mean); joint angles (RMS difference to the trial mean, degrees);
5. validates the marker pipeline on the closed loop (``validate=True``; the paper's Tables I and
   II): the simulated coordinates give the model's virtual markers, written as a synthetic and a
   noisy copy (:mod:`neuromech.markers`, seeded skin-artefact model) to ``out_dir/markers``,
   inverse kinematics on each, and the RMS of the joint angles (Table I, deg) and of the CoM,
   torso and left-calcaneus positions (Table II, m) against the simulation;
6. writes tables (Markdown + CSV, :mod:`neuromech.tables`) and figures (PNG, :mod:`neuromech.plots`).

Activations: muscle-driven, they are the recorded excitations. Otherwise the closed loop records torques, not the allocation's activations, so the activation
time series of the eight measured muscles are recomputed after the run by the same static
optimization (rigid tendon, sum of squared activations and reserve controls, reserves on the
actuated coordinates) on the recorded states and torques at each recorded tick (strictly convex:
the same optimum as in the loop; the last tick is checked against the loop's own activations, the
difference is ``activation_check``). The reference trials carry synthetic surface EMG
(``<trial>_emg.mot``, 2 kHz, :func:`neuromech.emg.synthetic_emg` of the activations that static
optimization gives for the trial's own torques; it leads them by a 40 ms electromechanical delay):
the comparison trials' EMG is processed to linear envelopes (30-500 Hz band-pass, rectification,
8 Hz low-pass, normalised to full activation by :func:`neuromech.emg.envelope_reference`), averaged
at the onsets, plotted with the activations and compared with them (table ``activation_emg``:
cross-correlation, lag, onsets; :func:`_emg_comparison`). A user's trials with real EMG files in
the same format go through the same functions.

A failed step (a trial or the closed loop raising, falling or blowing up) is reported in the status
table and the progress lines; everything computed until then is still written.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from . import balance, plots, reference_trials, tables
from . import config as _config
from . import emg as _emg
from . import io as _nio
from . import markers as _markers
from ._core import MuscleSet, PathSet
from .balance import posthoc_activations
from .emg import PAPER_MUSCLES
from .surrogate import (
    DEFAULT_OUTPUTS,
    Surrogate,
    _check_axes,
    _check_linear_outputs,
    fit_surrogate,
    trial_table,
)

__all__ = [
    "DIRECTIONS",
    "TrialFailed",
    "EXPERIMENT_CONFIG",
    "LARGE_TRANSLATION_CONFIG",
    "default_config",
    "LARGE_TRANSLATION_SURROGATE_FIT",
    "SURROGATE_FIT",
    "SURROGATE_FIT_OPTIONS",
    "default_surrogate_fit",
    "fit_trial_surrogate",
    "FLOWCHART_ROWS",
    "ACTIVATION_LEAD",
    "MUSCLE_DRIVEN",
    "MUSCLE_DRIVEN_ACTIVATION",
    "PAPER_RESULTS",
    "TABLE_CAPTIONS",
    "ExperimentResult",
    "displacements",
    "marker_validation",
    "posthoc_activations",
    "run_balance_experiment",
]


class TrialFailed(RuntimeError):
    """A reference trial fell or diverged: its direction stops (reported without a traceback)."""


#: Platform translation [m] per direction name (ground x is anterior).
DIRECTIONS = {"anterior": 0.06, "posterior": -0.06}

#: The controller of the trials and the closed loop: the paper's gains and delay, with the CoM
#: target re-centring over the support foot through a critically damped follower of time constant
#: 1 s (standing humans bring the CoM back over a translated foot within a few seconds). The CoM
#: then moves ~5 cm in ground during a trial, the span the eq. 1 surrogates are fitted over. With
#: the CoM held in space it moved ~1.6 mm, the fitted surfaces were extrapolations, and the
#: posterior closed loop fell at 1.3 s. T = 0.5 s and 0.7 s also completed (seed 0), T = 0.3 s fell
#: in the trials; T = 1 s completed both directions for seeds 0-3 and tracked the trial mean best.
EXPERIMENT_CONFIG = balance.BalanceConfig(com_follows_support=True, com_follow_time=1.0)

#: The controller for translations beyond 6 cm (the paper's 12 cm): EXPERIMENT_CONFIG's kp, ki and
#: delay, kd = 6 (damping ratio 0.95 where EXPERIMENT_CONFIG's 4 has 0.63), the horizontal CoM by
#: the capture-point law (gain 1.5; Englsberger et al. 2011) with the law's CoP kept 2 cm inside
#: the support spheres' centres at the heel, let reach them across the foot, and kept from the
#: toes by :func:`neuromech.balance.scheduled_toe_margin` of the translation's ideal ankle strategy
#: (0 at -12 cm, 1.45 cm at -8 cm, 2 cm anterior), the CoM target following the support at once,
#: and the support's unilateral friction limits (SupportWrenchLimits: every sphere pushes with
#: >= 5 N, |F_x| + |F_z| <= 0.6 F_y). EXPERIMENT_CONFIG's PID ankle strategy loses the foot at 12
#: cm (its demanded CoP leaves the heel 0.3 s after the onset). Measured on the reference trials'
#: randomized gains (torque-driven, subject 1, onsets 1-3 s): seeds 0-7, 2.5 s after the onset, 8
#: of 8 at each of -6, -7, ..., -12 cm and at +8 and +12 cm; seeds 0-5, 4 s after the onset, 6 of
#: 6 at -12, -8, +6 and +10 cm; subject 2, seeds 0-5, 2.5 s: 6 of 6 at -6, -8, -10 and +12 cm, 4
#: of 6 at -12 cm. Why: at -12 cm the ideal ankle strategy
#: (:func:`neuromech.balance.ankle_strategy_margin`) ends only 1.9 cm inside the toe spheres, so
#: a 2 cm toe margin fell there (0 of 6), but a zero toe margin fell at -6 and -8 cm (0 of 4: the
#: foot rocks on its toe spheres); a 2 cm lateral margin fell at -12 cm (0 of 6), a zero heel
#: margin at +12 cm (0 of 6); with kd 4, -12 cm lost 4 of 6 at 2.2-2.3 s after the onset (a
#: growing lateral swing-foot oscillation, period ~0.65 s). Session 9's configuration (kd 4, 2 cm
#: on every side) fell at -12 cm in every variant tried and lost 2 of 4 +12 cm trials at 4 s. The
#: least load per sphere trades the same way as the toe margin (5 N: -10, -12 cm; 20 N: -6, -8
#: cm; none of 5-40 N held all four), and no CoM follow time held all sizes. -13 cm (ideal margin
#: 0.9 cm) and -14 cm fall. Up to 6 cm the experiment keeps EXPERIMENT_CONFIG (the paper's 6 cm
#: comparisons).
LARGE_TRANSLATION_CONFIG = replace(
    EXPERIMENT_CONFIG,
    kd=6.0,
    com_follow_time=0.0,
    capture_point_gain=1.5,
    capture_point_cop_margin=0.02,
    capture_point_toe_margin_auto=True,
    capture_point_lateral_margin=0.0,
    support_limits=True,
    support_min_load=5.0,
)


def _large(translation: float) -> bool:
    """Whether a platform translation [m] (either sign) is beyond the paper's 6 cm, where the
    experiment's large-translation controller and surrogate fit apply."""
    return abs(translation) > 0.06 + 1e-9


def default_config(translation: float) -> balance.BalanceConfig:
    """The experiment's controller for a platform translation of ``translation`` [m] (either
    sign): :data:`EXPERIMENT_CONFIG` up to 6 cm, :data:`LARGE_TRANSLATION_CONFIG` beyond."""
    return LARGE_TRANSLATION_CONFIG if _large(translation) else EXPERIMENT_CONFIG


#: The options of :func:`neuromech.surrogate.fit_surrogate` the experiment passes on
#: (``run_balance_experiment(surrogate_fit=...)``).
SURROGATE_FIT_OPTIONS = frozenset({"min_span", "axes", "linear_outputs"})

#: The experiment's surrogate fit: eq. 1 with the terms chosen along the samples' principal axes,
#: those across a path narrower than 1 cm not fitted (surfaces constant across it). The 12 cm
#: posterior trials' CoM path is a near-line (major span 10.7 cm, minor 5.4 mm) and the closed
#: loop strays up to 1.2 cm from it: fitted across those 5 mm (the default of
#: :func:`neuromech.surrogate.fit_surrogate`) the surfaces asked the swing foot 12 cm across and
#: the closed loop fell (seeds 0-2, 0 of 3); with this fit it completed 3 of 3 (session 15; CoM
#: mean distance 27-29 mm then, 1.0-1.3 mm since the forward forces and the torso x fitted
#: linear, :data:`LARGE_TRANSLATION_SURROGATE_FIT`). At 6 cm (lateral span < 1 mm, Y's terms
#: already dropped) the figures are the same to 0.1 mm.
SURROGATE_FIT = {"axes": "principal", "min_span": 0.01, "linear_outputs": ()}

#: The surrogate fit beyond 6 cm (with :data:`LARGE_TRANSLATION_CONFIG`): :data:`SURROGATE_FIT`
#: with the lateral outputs (swing foot and torso z) and the torso's x fitted linear. The trials'
#: lateral sway (at 12 cm anterior a 5 cm hump of the torso while the CoM passes) is not a
#: function of the CoM position; as a quadratic it asked the closed loop to sway again wherever
#: its CoM went. The trials' torso x lags the CoM and returns along another path (at -12 cm the
#: quadratic's slope along the path ran from -1.1 to +3.2); once the muscle-driven plant made
#: the forces static optimization asked for (``muscle_allocation``'s ``forward_forces``) that
#: row made the -12 cm loop fall as it did torque-driven. Measured (muscle-driven, trial seeds
#: 0-2, 2 trials, with the forward forces' first, secant version), lateral rows linear -> also
#: torso x linear: 8 cm 5 -> 6 of 6 completed, 10 cm 6 -> 6 (posterior torso 8.5-9.9 -> 3.2-4.4
#: mm RMS), 12 cm 3 -> 6 (posterior 0 of 3 -> 3 of 3, CoM mean distance 0.9-1.1 mm, torso 14-20
#: mm; anterior CoM 0.3-1.0 -> 0.6-0.9 mm, swing foot 20-53 -> 25-54 mm, torso 17.5-20.7 ->
#: 14.5-18.5 mm); with the tangent: 12 cm 6 of 6, CoM 0.6-1.6 / 1.0-1.3 mm, torso 14-22 mm
#: (anterior / posterior). At 6 cm the experiment keeps
#: :data:`SURROGATE_FIT`: there linear lateral rows moved the demo's figures by at most 0.2 mm, but
#: in the robustness sweep (6 cm anterior) one SO step failed (lengths +30%) and the
#: nominal-model controller held 16 of 29 bodies instead of 17 (pelvis width -10% fell).
LARGE_TRANSLATION_SURROGATE_FIT = {
    **SURROGATE_FIT,
    "linear_outputs": ("swing_foot_z", "torso_x", "torso_z"),
}


def default_surrogate_fit(translation: float) -> dict:
    """The experiment's surrogate fit for a platform translation of ``translation`` [m] (either
    sign): :data:`SURROGATE_FIT` up to 6 cm, :data:`LARGE_TRANSLATION_SURROGATE_FIT` beyond (as
    :func:`default_config`)."""
    return LARGE_TRANSLATION_SURROGATE_FIT if _large(translation) else SURROGATE_FIT


#: Task points compared with the trials: name -> (body, station [m]) as the controller's tasks.
TASK_POINTS = {"swing foot": ("calcn_l", (0.0, 0.0, 0.0)), "torso": ("torso", (0.0, 0.3, 0.0))}

#: The muscle-driven closed loop's options for :func:`neuromech.balance.run`: the 92 Thelen
#: muscles with rigid tendons (the force model static optimization assumes) and activation =
#: excitation (the issue allows either; with first-order activation dynamics on top of the 60 ms
#: delay the model fell at 2.7 s of the anterior 3 s run). Measured 6 cm anterior/posterior, 3 s,
#: subject 1: both completed, SO feasible on every tick, max reserve 0.17 N m, CoM relative to
#: the support max 5.75 cm.
MUSCLE_DRIVEN = {"muscles": True, "rigid_tendon": True, "activation_dynamics": False}

#: The same with the muscles' first-order activation dynamics (Thelen 2003: 15 / 50 ms) and the
#: allocation's computed-muscle-control excitations (``muscle_allocation(activation_lead=)``):
#: ACTIVATION_LEAD = 5 ms, starting from :func:`neuromech.balance.starting_activations`.
#: Measured 3 s, 6 cm, subject 1, from the default activations (0.05): anterior / posterior
#: completed, max reserve 1.4 / 2.4 N m; with 10 ms 14 / 8.2 N m, with 20 and 30 ms the anterior
#: run fell; with the translation at 0.3 s the start-up transient made 202 N m at the stance
#: ankle, from the starting activations 0.32 N m. From the starting activations, 3 s, 0.5 s
#: onset: anterior / posterior completed, max reserve 0.31 / 0.31 N m, CoM relative to the
#: support max 5.92 / 5.82 cm.
MUSCLE_DRIVEN_ACTIVATION = {"muscles": True, "rigid_tendon": True, "activation_dynamics": True}
ACTIVATION_LEAD = 0.005

#: A reference trial whose CoM moves more than this many times the platform translation relative
#: to the base of support has diverged (it may still end upright) and stops that direction.
DIVERGENCE_FACTOR = 3.0

#: The paper's headline result [mm] (Mansouri et al. 2017, abstract and Results): simulated CoM
#: within 7 mm (anterior) and 13 mm (posterior) average Euclidean distance of the trial mean; the
#: subtasks (swing foot, torso) within 2 cm RMS.
PAPER_RESULTS = {"anterior": 7.0, "posterior": 13.0, "subtask RMS": 20.0}

#: Task positions of Table II (the paper's): whole-body CoM, torso and left calcaneus mass centres.
TABLE_II_POINTS = {"CoM": None, "torso": ("torso", None), "left calcaneus": ("calcn_l", None)}

#: Comparison labels of Tables I and II.
VALIDATION_COPIES = ("simulated-to-synthetic", "simulated-to-noisy")

#: Rows of the validation flowchart's table (:func:`marker_validation` with ``flowchart=True``):
#: simulated markers -> copy (.trc) -> inverse kinematics -> joint angles and task positions.
FLOWCHART_ROWS = (
    "markers: copy vs simulated, RMS [mm]",
    "IK: marker error, median of the frames' RMS [mm]",
    "IK: marker error, max [mm]",
    "joint angles (Table I): smallest RMS [deg]",
    "joint angles (Table I): largest RMS [deg]",
    "task positions (Table II): smallest RMS [mm]",
    "task positions (Table II): largest RMS [mm]",
)

#: LaTeX captions of the tables the experiment writes (``<name>.tex`` beside ``.md`` and ``.csv``).
TABLE_CAPTIONS: dict[str, str] = {
    "status": (
        "Status of the closed loop per perturbation direction, its wall time, and how far inside"
        " the support foot the centre of pressure its controller demanded stayed (smallest"
        " margin [m]; when it first left the foot [s]), and the final capture point's margin"
        " inside the foot of an ideal ankle strategy with the same delay (linear inverted"
        " pendulum) [m]"
    ),
    "com_displacement": "CoM displacement relative to the base of support: simulated vs trial mean",
    "task_position_rms": "Swing-foot and torso position RMS, simulated vs trial mean",
    "paper_comparison": (
        "Simulated and fitted trial vs the trial mean, beside the paper's figures"
    ),
    "joint_angle_rms": "Joint-angle RMS, simulated vs trial mean",
    "angular_momentum": "Whole-body angular momentum about the mass centre after the onset",
    "activations": "Simulated activations of the 8 measured muscles",
    "activation_emg": "Simulated activations vs the trials' EMG linear envelopes",
    "priority_orders": "The closed loop under the task priority orders whose primary task is not the CoM",
    "surrogate": "Surrogate response surfaces: coefficients and fit quality",
    "table_I_joint_angles": "Table I: joint-angle RMS of inverse kinematics on synthetic and noisy markers",
    "table_II_positions": "Table II: CoM, torso and left-calcaneus position RMS on synthetic and noisy markers",
    "validation_flowchart": "The validation flowchart's numbers: simulated markers, their copies, IK, Tables I and II",
}


@dataclass
class ExperimentResult:
    """What :func:`run_balance_experiment` computed and wrote.

    ``status[direction]``: ``"completed"``, a closed-loop status (``"fell"``...) or ``"failed: ..."``.
    ``com[direction]``: simulated CoM displacement relative to the base of support (time from
    onset x ``x``, ``z``, ``distance`` [m]); ``com_trials[direction]``: the same per comparison
    trial; ``com_fitted[direction]``: the same of the trial the surrogates were fitted on.
    ``tasks[direction][task]`` / ``tasks_trials[direction][task]`` / ``tasks_fitted[direction][task]``:
    swing foot and torso displacements (``x``, ``y``, ``z`` [m]). ``q`` / ``q_trials``:
    coordinates (model units).
    ``activations[direction]``: time x model muscles of the eight measured muscles.
    ``emg[direction]``: the comparison trials' mean EMG linear envelope of the eight muscles (time
    from onset x channels, normalised by :func:`neuromech.emg.envelope_reference` so that full
    activation is 1); ``emg_comparison[direction]``: per muscle the comparison of the simulated
    activation with it (:func:`_emg_comparison`).
    ``validation[direction]``: (Table I, Table II) of :func:`marker_validation` on the closed loop;
    ``validation_flowchart[direction]``: the validation flowchart's numbers (:data:`FLOWCHART_ROWS`).
    ``angular_momentum[direction]`` / ``angular_momentum_trials[direction]``: the whole-body
    angular momentum about the mass centre (:func:`neuromech.balance.angular_momentum`, time from
    onset x ``x``, ``y``, ``z`` [kg m^2/s]) of the closed loop and of each comparison trial.
    ``priority_orders[direction]``: the closed loop under the other task priority orders
    (:func:`_priority_orders`). ``support_margin[direction]``: the closed loop's
    :func:`neuromech.balance.support_margin` (how far inside the support foot the controller's
    demanded centre of pressure stayed, and when it first left it); ``cop[direction]``: the
    closed loop's :func:`neuromech.balance.centre_of_pressure` (time from onset).
    ``ankle_strategy[direction]``: :func:`neuromech.balance.ankle_strategy_margin` of the closed
    loop's translation with the controller's delay (what an ideal ankle strategy could recover).
    ``surrogate_distance[direction]``: the largest distance [m] of the closed loop's CoM ground
    projection from the path of the samples its surrogates were fitted on
    (:meth:`neuromech.surrogate.SurrogateDomain.distance`): how far the surfaces were extrapolated.
    ``surrogate_trace[direction]``: that CoM projection (``x``, ``z`` [m], ground) and its
    ``distance`` [m] from the path, indexed by time from the onset [s].
    ``tables``: name -> DataFrame (each also written as ``name.md`` / ``name.csv``);
    ``figures``: name -> PNG path (``figure_objects``: name -> the matplotlib Figure); ``timings``: step -> wall seconds.
    """

    out_dir: Path
    status: dict[str, str] = field(default_factory=dict)
    com: dict[str, pd.DataFrame] = field(default_factory=dict)
    com_trials: dict[str, list[pd.DataFrame]] = field(default_factory=dict)
    tasks: dict[str, dict[str, pd.DataFrame]] = field(default_factory=dict)
    tasks_trials: dict[str, dict[str, list[pd.DataFrame]]] = field(default_factory=dict)
    com_fitted: dict[str, pd.DataFrame] = field(default_factory=dict)
    tasks_fitted: dict[str, dict[str, pd.DataFrame]] = field(default_factory=dict)
    q: dict[str, pd.DataFrame] = field(default_factory=dict)
    q_trials: dict[str, list[pd.DataFrame]] = field(default_factory=dict)
    activations: dict[str, pd.DataFrame] = field(default_factory=dict)
    activation_check: dict[str, float] = field(default_factory=dict)
    emg: dict[str, pd.DataFrame] = field(default_factory=dict)
    emg_comparison: dict[str, pd.DataFrame] = field(default_factory=dict)
    validation: dict[str, tuple[pd.DataFrame, pd.DataFrame]] = field(default_factory=dict)
    validation_flowchart: dict[str, pd.DataFrame] = field(default_factory=dict)
    angular_momentum: dict[str, pd.DataFrame] = field(default_factory=dict)
    angular_momentum_trials: dict[str, list[pd.DataFrame]] = field(default_factory=dict)
    priority_orders: dict[str, pd.DataFrame] = field(default_factory=dict)
    support_margin: dict[str, dict] = field(default_factory=dict)
    cop: dict[str, pd.DataFrame] = field(default_factory=dict)
    ankle_strategy: dict[str, dict] = field(default_factory=dict)
    surrogate_distance: dict[str, float] = field(default_factory=dict)
    surrogate_trace: dict[str, pd.DataFrame] = field(default_factory=dict)
    surrogates: dict = field(default_factory=dict)
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)
    figure_objects: dict = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when every direction's closed loop completed."""
        return bool(self.status) and all(s == "completed" for s in self.status.values())


def fit_trial_surrogate(
    model, q: pd.DataFrame, metadata: dict | None = None, **fit_options
) -> tuple[Surrogate, pd.DataFrame]:
    """The eq. 1 surrogates of a trial's coordinates ``q`` (time x coordinates, model units): the
    swing-foot and torso task points of :data:`TASK_POINTS` over the CoM ground projection, and
    the table they were fitted on (:func:`neuromech.surrogate.trial_table`,
    :func:`neuromech.surrogate.fit_surrogate` with :data:`SURROGATE_FIT` updated by
    ``fit_options``: ``min_span``, ``axes``, ``linear_outputs``; e.g.
    ``**default_surrogate_fit(translation)`` for the experiment's fit of another size)."""
    options = _surrogate_fit_options(fit_options)
    table = trial_table(model, q, swing_foot=TASK_POINTS["swing foot"], torso=TASK_POINTS["torso"])
    return fit_surrogate(table, metadata=metadata, **options), table


def _surrogate_fit_options(given: dict | None, base: dict = SURROGATE_FIT) -> dict:
    """``base`` updated by ``given``; ValueError for an unknown or bad option."""
    unknown = sorted(set(given or {}) - SURROGATE_FIT_OPTIONS)
    if unknown:
        raise ValueError(
            f"surrogate fit options {unknown} unknown; choose from {sorted(SURROGATE_FIT_OPTIONS)}"
        )
    options = {**base, **(given or {})}
    _check_axes(options["axes"], "surrogate fit")
    span = options["min_span"]
    number = isinstance(span, (int, float)) and not isinstance(span, bool)
    if not (number and np.isfinite(span) and span >= 0):
        raise ValueError(f"surrogate fit: min_span must be a finite number >= 0 m, got {span!r}")
    options["linear_outputs"] = _check_linear_outputs(
        options["linear_outputs"], DEFAULT_OUTPUTS, "surrogate fit"
    )
    return options


def displacements(model, q: pd.DataFrame, onset: float) -> tuple[pd.DataFrame, dict]:
    """CoM and task-point displacements relative to the base of support along ``q`` (time x
    coordinates, model units, index time [s]), from their values at the first sample, indexed by
    time from the perturbation ``onset`` [s]. Returns (CoM: ``x``, ``z``, ``distance`` = ground-
    plane Euclidean norm [m]; {task: ``x``, ``y``, ``z`` [m]})."""
    names = list(model.coordinate_names)
    Q = q[names].to_numpy(float)
    base = np.stack([np.asarray(model.body_transform(r, "calcn_r"))[:3, 3] for r in Q])
    t = pd.Index(np.asarray(q.index, float) - onset, name="time")
    com = np.stack([np.asarray(model.center_of_mass(r)).ravel() for r in Q]) - base
    com -= com[0]
    c = pd.DataFrame({"x": com[:, 0], "z": com[:, 2]}, index=t)
    c["distance"] = np.hypot(c.x, c.z)
    out = {}
    for task, (body, station) in TASK_POINTS.items():
        s = np.asarray(station, float)
        p = np.stack([np.asarray(model.station_position(r, body, s)).ravel() for r in Q]) - base
        out[task] = pd.DataFrame(p - p[0], index=t, columns=["x", "y", "z"])
    return c, out


def _emg_comparison(
    activations: pd.DataFrame,
    emg_files: Sequence,
    onsets: Sequence[float],
    onset: float,
    after: float,
    references: Sequence[float | None] | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The trials' EMG (``emg_files``: EMG ``.mot``/``.sto``/``.csv`` of the eight muscles, trial
    onsets ``onsets`` [s]) as linear envelopes (:func:`neuromech.emg.process_emg`: raw EMG gets the
    30-500 Hz band-pass, rectification and 8 Hz low-pass, all zero-lag; files that already hold
    envelopes are only clipped), normalised by each trial's full-activation reference
    (``references``: the EMG level of full activation, e.g. an MVC's envelope, or
    :func:`neuromech.emg.envelope_reference` for the synthetic EMG; None: each channel's maximum),
    aligned at the onsets and averaged on a grid at the EMG rate over [-onset, after] s. Channels
    are found by :func:`neuromech.emg.channel_name` or the usual spellings
    (:func:`neuromech.emg.find_channel`). Then per muscle :func:`neuromech.emg.compare_with_activation`
    of the simulated ``activations`` (time from onset x model muscles) with that mean: Pearson
    correlation at zero lag and its maximum over +-0.2 s, the lag [s] (negative: the EMG leads),
    and the onsets (baseline the 0.4 s before the perturbation; NaN when no burst rises above it).
    A muscle whose simulated activation is constant, or that no trial recorded, has NaN
    correlations. Returns (mean envelope, comparison table indexed by muscle)."""
    refs = (
        list(references) if references is not None else [_emg.envelope_reference()] * len(emg_files)
    )
    envs, fs = [], None
    for path, o, ref in zip(emg_files, onsets, refs):
        raw = _emg.read_emg(path)
        fs = raw.attrs["fs"]
        # The eight muscles' channels under their canonical names.
        names = {
            c: _emg.channel_name(label)
            for label in PAPER_MUSCLES
            if (c := _emg.find_channel(raw.columns, label)) is not None
        }
        if not names:
            raise ValueError(
                f"{path}: none of the eight measured muscles' EMG channels (e.g. "
                f"{_emg.channel_name('gluteus maximus')}); it has {list(raw.columns)}"
            )
        raw = raw[list(names)].rename(columns=names)
        known = ref is not None and np.isfinite(float(ref))
        e = _emg.process_emg(raw, normalisation=float(ref) if known else "max")
        envs.append(e.set_axis(np.asarray(e.index, float) - o, axis=0))
    n = int(np.floor((onset + after) * fs + 1e-9)) + 1
    t = -onset + np.arange(n) / fs
    cols = [c for c in (_emg.channel_name(m) for m in PAPER_MUSCLES) if any(c in e for e in envs)]
    mean = pd.DataFrame(
        {c: _mean_frame([e[[c]] for e in envs if c in e], t)[c] for c in cols},
        index=pd.Index(t, name="time"),
    )
    sim = _emg.paper_muscle_activations(activations)
    rows = {}
    for label in PAPER_MUSCLES:
        c = _emg.channel_name(label)
        row = dict.fromkeys(
            ["r at zero lag", "r max", "lag [s]", "onset EMG [s]", "onset activation [s]"], np.nan
        )
        if c in mean and np.ptp(sim[c].to_numpy()) > 1e-9:
            cmp_ = _emg.compare_with_activation(mean[c], sim[c], baseline=(-min(onset, 0.4), -0.02))
            row.update(
                {
                    "r at zero lag": cmp_.r0,
                    "r max": cmp_.r_max,
                    "lag [s]": cmp_.lag,
                    "onset EMG [s]": cmp_.onset_emg,
                    "onset activation [s]": cmp_.onset_activation,
                }
            )
        rows[label] = row
    table = pd.DataFrame(rows).T
    table.index.name = "muscle"
    return mean, table


def _paper_columns() -> list[str]:
    return [m for ms in PAPER_MUSCLES.values() for m in ms]


def run_balance_experiment(
    out_dir: str | Path = "neuromech-out",
    *,
    subject: balance.Subject = balance.SUBJECT_1,
    directions: Sequence[str] = ("anterior", "posterior"),
    n_trials: int = 4,
    duration: float = 2.5,
    onset: float = 0.5,
    muscles: bool = True,
    muscle_driven: bool = True,
    activation_dynamics: bool = False,
    seed: int = 0,
    figures: bool = True,
    progress: Callable[[str], object] | None = print,
    config: balance.BalanceConfig | None = None,
    validate: bool = True,
    priority_orders: bool = True,
    integration: dict | None = None,
    translation: float = 0.06,
    trials_dir: str | os.PathLike | None = None,
    surrogate_fit: dict | None = None,
    forward_forces: bool = True,
) -> ExperimentResult:
    """Runs the experiment (module documentation) and writes it to ``out_dir``.

    ``n_trials`` (>= 2) reference trials per direction: the first fits the surrogates, the others
    give the mean +- SD (SD needs >= 3 trials); ``duration`` [s] of every run, the closed loop's
    perturbation at ``onset`` [s], the trials' at onset + U[0, 0.2] s (all compared over
    [-onset, duration - onset] s from their onsets); ``muscles``: static optimization of the 92
    muscles at every control step; ``muscle_driven`` (with ``muscles``): the activations drive
    the muscles (:data:`MUSCLE_DRIVEN`), else the allocation's muscle torques are applied to the
    torque-driven model; ``activation_dynamics`` (muscle-driven): with the muscles' activation
    dynamics (:data:`MUSCLE_DRIVEN_ACTIVATION`, excitations by :data:`ACTIVATION_LEAD`);
    ``forward_forces`` (muscle-driven): static optimization of the forward muscles' own forces
    (:func:`neuromech.balance.muscle_allocation`'s ``forward_forces``; False: OpenSim's force at
    full activation per unit activation, which the moving plant does not make); ``seed``: trial seeds seed + 100 d + k. ``progress``: called
    with one line per step (``None``: silent). ``config``: the controller of the trials and the
    closed loop, default :func:`default_config` of the largest translation (:data:`EXPERIMENT_CONFIG`
    up to 6 cm); ``validate``: Tables I and II on the closed loop
    (:func:`marker_validation`, noise seed ``seed + d``); ``priority_orders``: the closed loop again
    under the 4 priority orders of the three tasks with another primary task than ``config``'s
    (table ``priority_orders``, see :func:`_priority_orders`); ``integration``: how the trials
    and closed loops are integrated (:func:`neuromech.simulate` keywords; default
    :data:`neuromech.balance.INTEGRATION`, ROS2 at 1e-3, and for the muscle-driven closed loops
    :data:`neuromech.balance.MUSCLE_DRIVEN_INTEGRATION`, ROS2 at 1e-4; run.json records both as
    ``integration`` and ``closed_loop_integration``); ``translation`` [m]: the platform
    translation's length (0 < translation <= 0.3; 0.4 m/s peak, 5 m/s^2, :data:`DIRECTIONS` gives
    the signs). Beyond 6 cm the default controller is :data:`LARGE_TRANSLATION_CONFIG`: at the
    paper's 12 cm (``translation=0.12``) the trials and the closed loops recover in both
    directions (see the README); a direction whose trial falls stops there with the reason in
    ``status``.
    ``trials_dir``: use the trials listed in that folder's manifest
    (:func:`neuromech.reference_trials.read_manifest`: a user's own, or an earlier run's
    ``trials/``) instead of generating them: per direction its trials in manifest order (the first
    fits the surrogates, >= 2 needed), their onsets, and the closed loop's translation from the
    first (``n_trials`` and ``translation`` are then not used; a missing manifest or trial file is
    a FileNotFoundError, a bad row a ValueError, both naming the file and line).
    ``surrogate_fit``: options of :func:`neuromech.surrogate.fit_surrogate` for the surrogates
    (``min_span``, ``axes``, ``linear_outputs``) over :func:`default_surrogate_fit` of the
    largest translation (:data:`SURROGATE_FIT` up to 6 cm; e.g. ``{"axes": "inputs",
    "min_span": 0.005, "linear_outputs": ()}``: fit_surrogate's own defaults).
    Returns an :class:`ExperimentResult`; raises ValueError for bad arguments (nothing run).
    """
    unknown = [d for d in directions if d not in DIRECTIONS]
    if unknown or not directions:
        raise ValueError(f"directions {list(directions)}: choose from {list(DIRECTIONS)}")
    if int(n_trials) < 2:
        raise ValueError(f"n_trials = {n_trials}: need >= 2 (one to fit, one to compare)")
    if not duration > onset > 0:
        raise ValueError(f"need duration > onset > 0 s; got duration {duration}, onset {onset}")
    if not 0 < translation <= 0.3:
        raise ValueError(f"translation = {translation} m: need 0 < translation <= 0.3 m")
    given_fit = surrogate_fit
    _surrogate_fit_options(given_fit)  # a bad option is a ValueError before anything runs
    shift = {d: np.sign(DIRECTIONS[d]) * float(translation) for d in DIRECTIONS}
    manifest = None
    if trials_dir is not None:
        manifest = reference_trials.read_manifest(trials_dir)
        for d in directions:
            rows = manifest[manifest.direction == d]
            if len(rows) < 2:
                raise ValueError(
                    f"{Path(trials_dir)}: {len(rows)} {d} trial(s) in the manifest; need >= 2 "
                    "(one to fit, one to compare)"
                )
            shift[d] = float(rows.translation.iloc[0])
    muscle_driven = muscles and muscle_driven
    activation_dynamics = muscle_driven and activation_dynamics
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = ExperimentResult(out_dir=out)
    t_start = time.perf_counter()

    def say(msg: str) -> None:
        if progress is not None:
            progress(f"[{time.perf_counter() - t_start:6.1f} s] {msg}")

    def timed(key: str, t0: float) -> None:
        res.timings[key] = time.perf_counter() - t0

    after = duration - onset
    integ = balance.closed_loop_integration(False, integration)  # the trials: torque-driven
    loop_integ = balance.closed_loop_integration(muscle_driven, integration)
    mode = (
        "muscle-driven (92 muscles, static optimization at every step)"
        if muscle_driven
        else "static optimization of the muscles"
        if muscles
        else "torque-driven"
    )
    say(
        f"balance experiment: subject {subject.height:g} m / {subject.mass:g} kg, "
        f"{list(directions)}, "
        + (f"{n_trials} trials each" if manifest is None else f"the trials of {trials_dir}")
        + f", {duration:g} s runs, "
        f"{mode}, integrator {integ.get('integrator', 'dormand_prince45')} -> {out}"
    )
    model = balance.single_leg_setup(subject).model  # same model for every run of this subject
    # Trial names start with the subject: s1, s2 (the paper's), or s for another.
    subject_tag = {balance.SUBJECT_1: "s1", balance.SUBJECT_2: "s2"}.get(subject, "s")
    largest = max(abs(shift[d]) for d in directions)
    cfg = default_config(largest) if config is None else config
    if config is None and cfg is not EXPERIMENT_CONFIG:
        say(
            f"translations of {largest * 100:g} cm: LARGE_TRANSLATION_CONFIG (capture-point CoM "
            "law, unilateral friction limits on the support)"
        )
    surrogate_fit = _surrogate_fit_options(given_fit, default_surrogate_fit(largest))
    bodies = list(model.body_names)
    for key in ("swing_body", "torso_body"):
        if getattr(cfg, key) not in bodies:
            raise ValueError(
                f"config.{key} = {getattr(cfg, key)!r} is not a body of the model; bodies: "
                + ", ".join(bodies)
            )
    cfg.priority_indices()  # a bad task name is a ValueError naming the tasks, before any run
    # The controller's configuration beside the results (neuromech demo --config reads it back).
    _config.write_config(
        cfg, out / "controller.toml", header="the controller configuration of this run"
    )
    # What was run, beside the results (rewritten at the end with the outcome).
    run_info = {
        "neuromech": _version(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "arguments": {
            "subject": asdict(subject),
            "directions": list(directions),
            "n_trials": int(n_trials),
            "duration": float(duration),
            "onset": float(onset),
            "muscles": bool(muscles),
            "muscle_driven": bool(muscle_driven),
            "activation_dynamics": bool(activation_dynamics),
            "forward_forces": bool(muscle_driven and forward_forces),
            "seed": int(seed),
            "validate": bool(validate),
            "priority_orders": bool(priority_orders),
            "integration": integ,
            "closed_loop_integration": loop_integ,
            "translation": float(translation),
            "trials_dir": None if trials_dir is None else str(trials_dir),
            "surrogate_fit": surrogate_fit,
            "config": "controller.toml",
        },
    }
    _write_run_info(out, run_info)
    failures: dict[str, str] = {}
    listed: list[dict] = []  # the generated trials, for the manifest
    try:
        for di, d in enumerate(directions):
            tr_q, tr_onset, tr_emg, tr_names, tr_ref = [], [], [], [], []
            try:
                # 0. What an ideal ankle strategy with the controller's delay could recover.
                res.ankle_strategy[d] = am = balance.ankle_strategy_margin(
                    balance.single_leg_setup(subject), translation=shift[d], delay=cfg.delay
                )
                say(
                    f"{d}: an ideal ankle strategy ({cfg.delay * 1000:.0f} ms delay) would end "
                    f"{shift[d] * 100:+.0f} cm with its capture point {am['margin'] * 100:.1f} cm "
                    "inside the foot"
                    + (" (negative: outside)" if am["margin"] < 0 else "")
                    + (
                        f"; the capture-point law's toe margin "
                        f"{balance.scheduled_toe_margin(am['margin']) * 100:.2f} cm"
                        if cfg.capture_point_toe_margin_auto
                        else ""
                    )
                )
                # 1. Reference trials: generated (and listed in the manifest), or the given ones.
                given = None if manifest is None else manifest[manifest.direction == d]
                count = n_trials if given is None else len(given)
                for k in range(count):
                    t0 = time.perf_counter()
                    if given is None:
                        name = f"{subject_tag}_{d[:3]}_{k + 1:02d}"
                        tr = reference_trials.generate_trial(
                            out / "trials",
                            name,
                            subject=subject,
                            translation=shift[d],
                            seed=seed + 100 * di + k,
                            onset_range=(onset, onset + 0.2),
                            after=after,
                            config=cfg,
                            integration=integ,
                        )
                        listed.append(dict(direction=d, **vars(tr)))
                        reference_trials.write_manifest(out / "trials", listed)
                        timed(f"{d} trial {k + 1}", t0)
                        say(
                            f"{d}: trial {k + 1}/{count} {name} ({tr.status}, onset "
                            f"{tr.onset:.2f} s)"
                        )
                        if tr.status != "completed":
                            raise TrialFailed(
                                f"reference trial {name} ended '{tr.status}' at "
                                f"{tr.end_time:.2f} s" + (f" ({tr.message})" if tr.message else "")
                            )
                        kin, t_on, emg_file = tr.kinematics, tr.onset, tr.emg
                        emg_ref = tr.emg_reference
                    else:
                        row = given.iloc[k]
                        name, kin, t_on, emg_file = row["name"], row.kinematics, row.onset, row.emg
                        emg_ref = row.emg_reference
                        say(f"{d}: trial {k + 1}/{count} {name} (given, onset {t_on:.2f} s)")
                    qk = reference_trials.read_trial(model, kin)
                    # A run can end upright yet have diverged (the CoM carried far off the
                    # foot): such a trial is no reference.
                    ck, _ = displacements(model, qk, t_on)
                    limit = DIVERGENCE_FACTOR * abs(shift[d])
                    if ck.distance.max() > limit:
                        raise TrialFailed(
                            f"reference trial {name} diverged: the CoM moved "
                            f"{ck.distance.max():.3f} m relative to the base of support "
                            f"(> {limit:.2f} m, {DIVERGENCE_FACTOR:g} x the translation)"
                        )
                    tr_q.append(qk)
                    tr_onset.append(t_on)
                    tr_emg.append(emg_file)
                    tr_names.append(name)
                    tr_ref.append(emg_ref)
                # 2. Surrogates from the first trial.
                t0 = time.perf_counter()
                s, table = fit_trial_surrogate(
                    model, tr_q[0], {"trial": tr_names[0], "direction": d}, **surrogate_fit
                )
                s.save(out / f"surrogate_{d}.json")
                res.surrogates[d] = s
                res.tables[f"surrogate_{d}"] = s.report()
                timed(f"{d} surrogate", t0)
                dropped = (
                    f"; not fitted ({'principal-axis' if s.axes == 'principal' else 'input'} "
                    f"span < {surrogate_fit['min_span'] * 1000:g} mm): "
                    f"{', '.join(s.dropped_terms)}"
                    if s.dropped_terms
                    else ""
                )
                linear = f"; linear: {', '.join(s.linear_outputs)}" if s.linear_outputs else ""
                say(
                    f"{d}: surrogates fitted (R² {s.r2.min():.3f}-{s.r2.max():.3f}{dropped}"
                    f"{linear})"
                )
                if figures:
                    fig = plots.surrogate_surface_figure(s, table)
                    _save(res, f"surrogate_{d}", fig, out / f"surrogate_{d}.png")
                # Comparison trials (all but the fitted one).
                cmp = list(zip(tr_q[1:], tr_onset[1:]))
                res.com_fitted[d], res.tasks_fitted[d] = displacements(model, tr_q[0], tr_onset[0])
                res.com_trials[d] = []
                res.tasks_trials[d] = {t: [] for t in TASK_POINTS}
                res.q_trials[d] = []
                for q, o in cmp:
                    c, tk = displacements(model, q, o)
                    res.com_trials[d].append(c)
                    for t in TASK_POINTS:
                        res.tasks_trials[d][t].append(tk[t])
                    res.q_trials[d].append(q.set_axis(np.asarray(q.index, float) - o, axis=0))
                # 3. Closed loop.
                t0 = time.perf_counter()
                setup = balance.single_leg_setup(subject, translation=shift[d], onset=onset)
                lead = ACTIVATION_LEAD if muscle_driven and activation_dynamics else 0.0

                def closed_loop(run_cfg: balance.BalanceConfig, setup=setup, lead=lead, s=s):
                    alloc = (
                        balance.muscle_allocation(
                            setup.model,
                            passive=muscle_driven,
                            activation_lead=lead,
                            forward_forces=muscle_driven and forward_forces,
                        )
                        if muscles
                        else None
                    )
                    ctrl = balance.make_controller(setup, run_cfg, surrogate=s, allocation=alloc)
                    start = {}
                    if activation_dynamics:  # from the activations of the first tick's torques
                        a0 = balance.starting_activations(setup, run_cfg, s)
                        alloc.set_initial_activations(a0)
                        start = {"activations0": a0}
                    run = balance.run(
                        setup,
                        ctrl,
                        duration=duration,
                        record_every=10,
                        **loop_integ,
                        **start,
                        **(
                            (MUSCLE_DRIVEN_ACTIVATION if activation_dynamics else MUSCLE_DRIVEN)
                            if muscle_driven
                            else {}
                        ),
                    )
                    return run, alloc

                r, alloc = closed_loop(cfg)
                timed(f"{d} closed loop", t0)
                res.status[d] = r.status
                res.support_margin[d] = sm = balance.support_margin(r)
                domain = res.surrogates[d].domain
                if domain is not None and len(r.data):
                    dist = domain.distance(r.data["com_x"], r.data["com_z"])
                    res.surrogate_distance[d] = float(np.max(dist))
                    t_rec = r.data["time"].to_numpy(float)
                    res.surrogate_trace[d] = pd.DataFrame(
                        {
                            "x": r.data["com_x"].to_numpy(float),
                            "z": r.data["com_z"].to_numpy(float),
                            "distance": dist,
                        },
                        index=pd.Index(t_rec - onset, name="time"),
                    )
                cp = balance.centre_of_pressure(setup, r)
                res.cop[d] = cp.set_axis(np.asarray(cp.index, float) - onset, axis=0)
                note = "; ".join(m for m in (r.message, balance.support_exit_note(r, sm)) if m)
                msg = f" ({note})" if note else ""
                say(f"{d}: closed loop {r.status} at {r.end_time:.2f} s{msg}")
                if priority_orders:
                    # 3b. The same loop under every other priority order of the three tasks.
                    t0 = time.perf_counter()
                    res.priority_orders[d] = _priority_orders(r, cfg, closed_loop)
                    timed(f"{d} priority orders", t0)
                    po = res.priority_orders[d]
                    say(
                        f"{d}: the {len(po)} priority orders with another primary task: "
                        f"{', '.join(sorted(set(po['status'])))}; CoM vs the default order max "
                        f"{po['max CoM difference'].max():.1e} m"
                    )
                qdf = r.data.set_index("time")[list(model.coordinate_names)]
                c, tk = displacements(setup.model, qdf, onset)
                res.com[d], res.tasks[d] = c, tk
                res.q[d] = qdf.set_axis(np.asarray(qdf.index, float) - onset, axis=0)
                if alloc is not None and muscle_driven:
                    # The simulated activations (= excitations without activation dynamics);
                    # the last record is the last tick.
                    names = list(PathSet(setup.model).names)
                    kind = "activation" if activation_dynamics else "excitation"
                    a = r.data.set_index("time")[[f"{n}.{kind}" for n in names]]
                    a.columns = names
                    ms = MuscleSet(setup.model)
                    a_min = [ms.parameters(ms.index(n))["minimum_activation"] for n in names]
                    inloop = (
                        np.asarray(alloc.activation_estimate)
                        if activation_dynamics
                        else np.asarray(alloc.activations) + a_min
                    )
                    res.activation_check[d] = float(np.abs(inloop - a.iloc[-1].to_numpy()).max())
                    a.index = a.index - onset
                    res.activations[d] = a[_paper_columns()]
                    say(
                        f"{d}: activations of the 8 measured muscles, muscle-driven "
                        f"(SO failures in the loop: {alloc.failures}/{alloc.steps}"
                        f"{_first_failure(alloc)}, max reserve {alloc.max_reserve:.2f} N m)"
                    )
                elif alloc is not None:
                    t0 = time.perf_counter()
                    a, _ = posthoc_activations(setup.model, r.data)
                    inloop = np.asarray(alloc.activations)
                    # The allocation's order is muscle_allocation's (path order, as `a`).
                    res.activation_check[d] = float(np.abs(inloop - a.iloc[-1].to_numpy()).max())
                    a.index = a.index - onset
                    res.activations[d] = a[_paper_columns()]
                    timed(f"{d} activations", t0)
                    say(
                        f"{d}: activations of the 8 measured muscles "
                        f"(SO failures in the loop: {alloc.failures}/{alloc.steps}"
                        f"{_first_failure(alloc)}, |post-hoc - loop| at the last tick "
                        f"{res.activation_check[d]:.1e})"
                    )
                with_emg = [k for k in range(1, len(tr_emg)) if tr_emg[k] is not None]
                if d in res.activations and with_emg:
                    # 4b. The simulated activations against the comparison trials' EMG (those
                    # that have EMG).
                    t0 = time.perf_counter()
                    res.emg[d], res.emg_comparison[d] = _emg_comparison(
                        res.activations[d],
                        [tr_emg[k] for k in with_emg],
                        [tr_onset[k] for k in with_emg],
                        onset,
                        after,
                        [tr_ref[k] for k in with_emg],
                    )
                    timed(f"{d} EMG", t0)
                    ec = res.emg_comparison[d]
                    say(
                        f"{d}: activations vs the trials' EMG envelopes: correlation "
                        f"{ec['r max'].min():.2f}-{ec['r max'].max():.2f} at lags "
                        f"{1000 * ec['lag [s]'].min():.0f} to {1000 * ec['lag [s]'].max():.0f} ms "
                        f"({ec['r max'].notna().sum()}/{len(ec)} muscles not constant)"
                    )
                if validate:
                    t0 = time.perf_counter()
                    t1, t2, flow = marker_validation(
                        setup.model,
                        qdf,
                        out / "markers",
                        stem=f"closed_loop_{d}",
                        seed=seed + di,
                        flowchart=True,
                    )
                    res.validation[d] = (t1, t2)
                    res.validation_flowchart[d] = flow
                    timed(f"{d} validation", t0)
                    say(
                        f"{d}: markers -> IK: joint angles synthetic <= "
                        f"{t1[VALIDATION_COPIES[0]].max():.1e} deg, noisy "
                        f"{t1[VALIDATION_COPIES[1]].min():.2f}-{t1[VALIDATION_COPIES[1]].max():.2f} "
                        f"deg; positions synthetic <= {t2[VALIDATION_COPIES[0]].max():.1e} m, noisy "
                        f"{t2[VALIDATION_COPIES[1]].min():.1e}-{t2[VALIDATION_COPIES[1]].max():.1e} m"
                    )
            except Exception as e:  # keep what exists, report the failure
                failures[d] = f"{type(e).__name__}: {e}"
                res.status[d] = f"failed: {failures[d]}"
                say(f"{d}: FAILED {failures[d]}")
                if progress is not None and not isinstance(e, TrialFailed):
                    progress(traceback.format_exc().rstrip())
    finally:
        t0 = time.perf_counter()
        _write_outputs(res, model, out, figures, say)
        timed("outputs", t0)
        res.timings["total"] = time.perf_counter() - t_start
        run_info.update(
            finished=datetime.now(timezone.utc).isoformat(timespec="seconds"),
            status=dict(res.status),
            timings={k: round(v, 3) for k, v in res.timings.items()},
            tables=sorted(res.tables),
            figures=sorted(res.figures),
        )
        _write_run_info(out, run_info)
        say(f"done: {len(res.tables)} tables, {len(res.figures)} figures in {out}")
    return res


def _version() -> str:
    from . import __version__

    return __version__


def _write_run_info(out: Path, info: dict) -> None:
    """``out/run.json``: versions, start and end time, the arguments, and (at the end) the status
    per direction, the timings and what was written."""
    (out / "run.json").write_text(json.dumps(info, indent=2, default=str) + "\n", encoding="utf-8")


def _priority_orders(reference, cfg: balance.BalanceConfig, closed_loop) -> pd.DataFrame:
    """The closed loop under each priority order of the three tasks whose primary task is not
    ``cfg.priority``'s (the CoM's by default: the seed paper's swap; 4 orders;
    ``closed_loop(config) -> (result, allocation)``), against ``reference`` (the run under
    ``cfg``): status, end time [s], max |CoM - reference CoM| [m] and max |tau - reference tau|
    [N m] over the common records. The seed paper reports that moving the CoM task off the top
    makes its model fall. Here the three 3-D tasks (9 coordinates) fit in the 13 DoF the support
    leaves, so at 6 cm the prioritized solution satisfies every task whatever the order and the
    runs equal the reference (measured 1e-15 m, 2e-13 N m, 2.5 s muscle-driven, before the
    forward forces; with them within 3.4e-8 m, their linearization at the last tick carrying the
    rounding on): the order matters only when tasks conflict, as under the 10 and 12 cm support
    limits, where three of the four orders fall."""
    import itertools

    com = ["com_x", "com_y", "com_z"]
    tau = [c for c in reference.data.columns if c.endswith("_tau")]
    rows = {}
    for order in itertools.permutations(balance.TASKS):
        if order[0] == cfg.priority[0]:
            continue
        r, _ = closed_loop(replace(cfg, priority=tuple(order)))
        n = min(len(r.data), len(reference.data))
        rows[" > ".join(order)] = {
            "status": r.status,
            "end time": float(r.end_time),
            "max CoM difference": float(
                np.abs(r.data[com].to_numpy()[:n] - reference.data[com].to_numpy()[:n]).max()
            ),
            "max torque difference": float(
                np.abs(r.data[tau].to_numpy()[:n] - reference.data[tau].to_numpy()[:n]).max()
            ),
        }
    t = pd.DataFrame(rows).T
    t.index.name = "priority"
    for c in ("end time", "max CoM difference", "max torque difference"):
        t[c] = t[c].astype(float)
    return t


def marker_validation(
    model,
    q: pd.DataFrame,
    folder: str | Path,
    *,
    stem: str = "markers",
    seed: int = 0,
    noise: _markers.SkinArtifactModel | None = None,
    flowchart: bool = False,
):
    """The validation of the paper's Tables I and II on a simulated motion ``q`` (time x
    coordinates, model units, index time [s]): the model's virtual markers, a synthetic and a
    noisy copy (``noise``, default :class:`neuromech.markers.SkinArtifactModel`, seeded) written
    to ``folder/{stem}_synthetic.trc`` / ``_noisy.trc``, inverse kinematics on each file, and
    Table I: RMS [deg] per rotational coordinate, Table II: RMS [m] of the 3-D distance of the CoM,
    torso and left-calcaneus positions (:data:`TABLE_II_POINTS`), columns
    :data:`VALIDATION_COPIES`. Returns (Table I, Table II), and with ``flowchart`` also the
    validation flowchart's numbers (:data:`FLOWCHART_ROWS`, one column per copy): how far each
    copy's markers, as read back from its file, are from the simulated ones (RMS of the 3-D
    distance over markers and frames), the IK's marker errors on it, and the ranges of Tables I and
    II."""
    from . import tools

    virtual = _markers.virtual_markers(model, q)
    files = _markers.write_marker_copies(virtual, folder, model=noise, seed=seed, stem=stem)
    ik, ik_err, marker_rms = {}, {}, {}
    names = list(dict.fromkeys(virtual.columns.get_level_values(0)))
    for c in VALIDATION_COPIES:
        path = files[c.split("-")[-1]]
        ik[c], ik_err[c] = tools.run_inverse_kinematics(model, path)
        if flowchart:
            back = _nio.read_trc(path)
            d = back[virtual.columns].to_numpy(float) - virtual.to_numpy(float)
            d = d.reshape(len(d), len(names), 3)
            marker_rms[c] = float(np.sqrt(np.mean(np.sum(d * d, axis=2))))
    rot = [n for n, r in zip(model.coordinate_names, model.coordinate_is_rotational) if r]
    t1 = tables.joint_angle_rms_table(q, ik, coordinates=rot)
    ref = tables.task_positions(model, q, TABLE_II_POINTS)
    t2 = tables.position_rms_table(
        ref, {c: tables.task_positions(model, v, TABLE_II_POINTS) for c, v in ik.items()}
    )
    if not flowchart:
        return t1, t2
    rows = FLOWCHART_ROWS
    flow = pd.DataFrame(
        {
            c: [
                1e3 * marker_rms[c],
                1e3 * float(ik_err[c]["rms_error"].median()),
                1e3 * float(ik_err[c]["max_error"].max()),
                float(t1[c].min()),
                float(t1[c].max()),
                1e3 * float(t2[c].min()),
                1e3 * float(t2[c].max()),
            ]
            for c in VALIDATION_COPIES
        },
        index=pd.Index(rows, name="stage"),
    )
    return t1, t2, flow


def _save(res: ExperimentResult, name: str, fig, path: Path) -> None:
    fig.savefig(path, dpi=110)
    res.figures[name] = path
    res.figure_objects[name] = fig


def _write_outputs(res: ExperimentResult, model, out: Path, figures: bool, say) -> None:
    dirs = [d for d in res.com if res.com_trials.get(d)]
    # Status.
    st = pd.DataFrame(
        {
            "status": pd.Series(res.status, dtype=object),
            "closed_loop_s": pd.Series(
                {d: res.timings.get(f"{d} closed loop", np.nan) for d in res.status}, dtype=float
            ),
            "min_cop_margin_m": pd.Series(
                {d: res.support_margin.get(d, {}).get("min_margin", np.nan) for d in res.status},
                dtype=float,
            ),
            "cop_exit_s": pd.Series(
                {d: res.support_margin.get(d, {}).get("exit_time", np.nan) for d in res.status},
                dtype=float,
            ),
            "ideal_ankle_margin_m": pd.Series(
                {d: res.ankle_strategy.get(d, {}).get("margin", np.nan) for d in res.status},
                dtype=float,
            ),
            "max_surrogate_distance_m": pd.Series(
                {d: res.surrogate_distance.get(d, np.nan) for d in res.status}, dtype=float
            ),
        }
    )
    st.index.name = "direction"
    res.tables["status"] = st
    # The closed loop under the other task priority orders.
    if res.priority_orders:
        cols = {}
        for d, t in res.priority_orders.items():
            cols[f"{d} status"] = t["status"]
            cols[f"{d} end time [s]"] = t["end time"]
            cols[f"{d} max CoM difference [m]"] = t["max CoM difference"]
            cols[f"{d} max torque difference [N m]"] = t["max torque difference"]
        po = pd.DataFrame(cols)
        po.index.name = "priority"
        res.tables["priority_orders"] = po
    # CoM displacement relative to the base of support: RMS and max of the distance.
    rows = {}
    for d in dirs:
        sim = res.com[d].distance.to_numpy()
        t = np.asarray(res.com[d].index, float)
        tr_rms, tr_max = [], []
        for c in res.com_trials[d]:
            tc = np.asarray(c.index, float)
            m = (tc >= t[0] - 1e-9) & (tc <= t[-1] + 1e-9)  # the simulated window
            v = c.distance.to_numpy()[m]
            tr_rms.append(tables.rms(v))
            tr_max.append(v.max())
        rows[d] = {
            "simulated RMS": float(tables.rms(sim)),
            "simulated max": float(sim.max()),
            "trials RMS mean": float(np.mean(tr_rms)),
            "trials RMS SD": _sd(tr_rms),
            "trials max mean": float(np.mean(tr_max)),
            "trials max SD": _sd(tr_max),
            "trials": len(tr_rms),
        }
    if rows:
        com = pd.DataFrame(rows).T
        com.index.name = "direction"
        com.attrs["units"] = "m"
        res.tables["com_displacement"] = com
        # Task positions vs the trial mean: RMS of the 3-D distance [m].
        pos = {}
        ang = {}
        paper = {}
        for d in dirs:
            t = np.asarray(res.com[d].index, float)
            sim = {"CoM": _xyz(res.com[d])} | res.tasks[d]
            mean = {"CoM": _mean_frame([_xyz(c) for c in res.com_trials[d]], t)}
            for task in TASK_POINTS:
                mean[task] = _mean_frame(res.tasks_trials[d][task], t)
            figures, pt = _paper_figures(sim, mean, d)
            pos[d] = pt[d]
            # A closed loop that fell is marked in its column's name: its figures cover the run
            # up to the fall, not a recovery.
            col = (
                d if res.status.get(d) == "completed" else f"{d} (closed loop {res.status.get(d)})"
            )
            paper[col] = figures
            # The same figures of the trial the surrogates were fitted on, over the same
            # window: what reproducing that trial exactly would score (the trials' own spread).
            fit = {"CoM": _mean_frame([_xyz(res.com_fitted[d])], t)} | {
                task: _mean_frame([res.tasks_fitted[d][task]], t) for task in TASK_POINTS
            }
            paper[f"{d} (fitted trial)"], _ = _paper_figures(fit, mean, d)
            paper[f"{d} (paper)"] = {"CoM mean distance": PAPER_RESULTS[d]} | {
                f"{task} RMS": PAPER_RESULTS["subtask RMS"] for task in TASK_POINTS
            }
            coords = [
                n for n, rot in zip(model.coordinate_names, model.coordinate_is_rotational) if rot
            ]
            qm = _mean_frame(res.q_trials[d], t, columns=list(res.q[d].columns))
            ang[d] = tables.joint_angle_rms_table(res.q[d], {d: qm}, coordinates=coords)[d]
        tp = pd.DataFrame(pos)
        tp.index.name = "task"
        tp.attrs["units"] = "m"
        res.tables["task_position_rms"] = tp
        pc = pd.DataFrame(paper)
        pc.index.name = "quantity [mm]"
        pc.attrs["units"] = "mm"
        pc.attrs["note"] = (
            "paper: Mansouri et al. 2017, CoM within 7 mm (anterior) / 13 mm (posterior) of the "
            "trial mean on average, subtasks within 2 cm RMS (upper bounds); fitted trial: the "
            "same figures of the trial the surrogates were fitted on (the trials' own spread)"
        )
        res.tables["paper_comparison"] = pc
        ja = pd.DataFrame(ang)
        ja.index.name = "coordinate"
        ja.attrs["units"] = "deg"
        res.tables["joint_angle_rms"] = ja
        # Whole-body angular momentum about the mass centre (u from the recorded q), after onset.
        am = {}
        for d in dirs:
            res.angular_momentum[d] = balance.angular_momentum(model, res.q[d])
            res.angular_momentum_trials[d] = [
                balance.angular_momentum(model, qt) for qt in res.q_trials[d]
            ]
            sim = _momentum_stats(res.angular_momentum[d])
            trials = [_momentum_stats(x) for x in res.angular_momentum_trials[d]]
            for k, label in enumerate(("peak of |L| after onset", "RMS of |L| after onset")):
                row = am.setdefault(label, {})
                row[f"{d} simulated"] = sim[k]
                row[f"{d} trials mean"] = float(np.mean([x[k] for x in trials]))
                row[f"{d} trials SD"] = _sd([x[k] for x in trials])
        amt = pd.DataFrame(am).T
        amt.index.name = "quantity"
        amt.attrs["units"] = "kg m^2/s"
        res.tables["angular_momentum"] = amt
    if res.activations:
        summ = {}
        for d, a in res.activations.items():
            for label, ms in PAPER_MUSCLES.items():
                v = a[list(ms)].mean(axis=1)
                summ[(d, "mean")] = summ.get((d, "mean"), {}) | {label: float(v.mean())}
                summ[(d, "peak")] = summ.get((d, "peak"), {}) | {label: float(v.max())}
            a.to_csv(out / f"activations_{d}.csv", float_format="%.17g")
        act = pd.DataFrame(summ)
        act.index.name = "muscle"
        res.tables["activations"] = act
    if res.emg_comparison:
        ec = pd.DataFrame(
            {f"{d} {c}": t[c] for d, t in res.emg_comparison.items() for c in t.columns}
        )
        ec.index.name = "muscle"
        ec.attrs["note"] = (
            "simulated activations vs the comparison trials' mean EMG linear envelope "
            "(synthetic EMG of the reference trials, neuromech.emg.synthetic_emg: it leads the "
            "activation by the 40 ms electromechanical delay); negative lag: the EMG leads"
        )
        res.tables["activation_emg"] = ec
        for d, e in res.emg.items():
            e.to_csv(out / f"emg_envelopes_{d}.csv", float_format="%.9g")
    if res.validation:
        for k, (name, units) in enumerate(
            (("table_I_joint_angles", "deg"), ("table_II_positions", "m"))
        ):
            t = pd.concat(
                {d: v[k] for d, v in res.validation.items()},
                axis=1,
                names=["direction", "comparison"],
            )
            t.columns = [f"{d} {c}" for d, c in t.columns]
            t.index.name = "coordinate" if k == 0 else "task"
            t.attrs["units"] = units
            res.tables[name] = t
    if res.validation_flowchart:
        t = pd.concat(res.validation_flowchart, axis=1, names=["direction", "comparison"])
        t.columns = [f"{d} {c}" for d, c in t.columns]
        res.tables["validation_flowchart"] = t
    for name, df in res.tables.items():
        caption = TABLE_CAPTIONS.get(
            name.rsplit("_", 1)[0] if name.startswith("surrogate_") else name
        )
        tables.write_table(
            df, out / name, caption=caption or name.replace("_", " "), floatfmt=".4g"
        )
    for d in dirs:
        res.com[d].to_csv(out / f"com_displacement_{d}.csv", float_format="%.17g")
    if not figures:
        return
    try:
        if dirs:
            fig = plots.com_displacement_figure(
                {d: res.com[d] for d in dirs},
                {d: res.com_trials[d] for d in dirs},
                components=["x", "z", "distance"],
            )
            _save(res, "com_displacement", fig, out / "com_displacement.png")
        for d in dirs:
            fig = plots.task_displacement_figure(res.tasks[d], res.tasks_trials[d])
            fig.suptitle(f"Task displacements relative to the base of support ({d})")
            _save(res, f"task_displacement_{d}", fig, out / f"task_displacement_{d}.png")
        am = [d for d in dirs if d in res.angular_momentum]
        if am:
            fig = plots.mean_sd_figure(
                {d: _with_norm(res.angular_momentum[d]) for d in am},
                {d: [_with_norm(x) for x in res.angular_momentum_trials[d]] for d in am},
                components=["x", "y", "z", "|L|"],
                unit="kg m²/s",
                title="Whole-body angular momentum about the mass centre (time from onset)",
            )
            _save(res, "angular_momentum", fig, out / "angular_momentum.png")
        dom = [d for d in dirs if d in res.surrogate_trace]
        if dom:
            fig = plots.surrogate_domain_figure(
                {d: res.surrogates[d].domain for d in dom},
                {d: res.surrogate_trace[d] for d in dom},
            )
            _save(res, "surrogate_domain", fig, out / "surrogate_domain.png")
        if res.cop:
            fig = plots.centre_of_pressure_figure(res.cop)
            fig.suptitle(
                "Centre of pressure relative to the support foot's points (time from onset)"
            )
            _save(res, "centre_of_pressure", fig, out / "centre_of_pressure.png")
        for d, a in res.activations.items():
            fig = plots.activation_emg_figure(a, res.emg.get(d))
            fig.suptitle(
                f"Simulated activations and the trials' mean EMG envelope (normalised), {d} "
                "translation (time from onset)"
            )
            _save(res, f"activations_{d}", fig, out / f"activations_{d}.png")
    except Exception as e:
        say(f"figures: FAILED {type(e).__name__}: {e}")


def _with_norm(L: pd.DataFrame) -> pd.DataFrame:
    """L (x, y, z) with its magnitude as a column ``|L|``."""
    return L.assign(**{"|L|": np.linalg.norm(L[["x", "y", "z"]].to_numpy(), axis=1)})


def _momentum_stats(L: pd.DataFrame) -> tuple[float, float]:
    """Peak and RMS of |L| [kg m^2/s] from the onset (time 0) on."""
    n = np.linalg.norm(L.to_numpy(), axis=1)[np.asarray(L.index, float) >= 0]
    return float(n.max()), float(np.sqrt(np.mean(n**2)))


def _sd(x: list[float]) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else float("nan")


def _paper_figures(track: dict, mean: dict, direction: str) -> tuple[dict, pd.DataFrame]:
    """The paper's headline figures of ``track`` (``"CoM"`` and the TASK_POINTS frames) against
    the trial ``mean`` on the same times [mm]: CoM mean ground-plane Euclidean distance, subtask
    RMS; and the position RMS table of :func:`neuromech.tables.position_rms_table` [m]."""
    pt = tables.position_rms_table(track, {direction: mean})
    dist = np.linalg.norm(
        track["CoM"][["x", "z"]].to_numpy() - mean["CoM"][["x", "z"]].to_numpy(), axis=1
    )
    figures = {"CoM mean distance": 1e3 * float(dist.mean())} | {
        f"{task} RMS": 1e3 * float(pt.loc[task, direction]) for task in TASK_POINTS
    }
    return figures, pt


def _first_failure(alloc) -> str:
    """' (the first at t = T s: status)' for an allocation with failed steps, else ''."""
    if not alloc.failures:
        return ""
    return (
        f" (the first at t = {alloc.first_failure_time:.3f} s: {alloc.first_failure_status.name})"
    )


def _xyz(c: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame({"x": c.x, "y": 0.0, "z": c.z}, index=c.index)


def _mean_frame(frames: list[pd.DataFrame], t, columns: list[str] | None = None) -> pd.DataFrame:
    cols = list(columns or frames[0].columns)
    mean, _ = plots.trial_mean_sd(frames, t, cols)
    # Ends a trial misses by rounding (< one sample) take its nearest value.
    return pd.DataFrame(mean, index=pd.Index(t, name="time"), columns=cols).ffill().bfill()
