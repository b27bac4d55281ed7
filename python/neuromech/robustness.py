"""Robustness of the balance platform to errors in the body model: the nominal subject's
controller settings and surrogates, fitted on the nominal body, drive bodies varied by the default
model's variation functions (all masses, all inertias, all lengths, upper-body-to-leg and
right-to-left mass redistribution, thigh +x% with shank -x%, pelvis width;
:data:`neuromech.default_model.VARIATIONS`), one at a time, as a :mod:`neuromech.sweep`. The
controller's internal model is each varied body's own (``controller_model="varied"``: the model
was made for this body) or the nominal subject's (``"nominal"``: the controller does not know the
body changed).

:func:`run_robustness` generates one reference trial on the nominal body, fits its eq. 1
surrogates (Mansouri et al. 2017), runs the closed loop on the nominal body and on every varied
one (in worker processes or on a Dask cluster), and writes ``robustness.csv`` / ``.md`` and
``robustness.png``. The surfaces are anchored to each body's start (:func:`anchored_surrogate`):
the nominal subject's response as displacements from where this body stands; the varied bodies'
tendons are fitted to their bones (the default model's ``tendon_slack="mid_range_varied"``,
unless ``fit_tendons=False``). Each row: the
variation and its level, the controller's model, whether the closed loop completed and when it ended, the varied body's
total mass, the swing hip's and knee's angles in its single-leg pose (flexed more when a shorter
leg would not lift the foot 10 cm), the CoM's largest excursion relative to the support foot and its height
drop, its RMS and largest distance from the nominal body's (relative to the foot), the smallest margin of the demanded centre of pressure inside the foot and, when
muscle-driven, the static optimization failures and the largest reserve torque.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import balance, reference_trials, sweep, tables
from .surrogate import Surrogate

__all__ = [
    "CONTROLLER_MODELS",
    "DEFAULT_LEVELS",
    "RobustnessResult",
    "anchored_surrogate",
    "closed_loop_case",
    "closed_loop_run",
    "com_trace",
    "run_robustness",
]

#: Levels of every variation in :func:`run_robustness` unless given (fractions: -0.3 is -30%).
DEFAULT_LEVELS = (-0.3, -0.1, 0.1, 0.3)

#: The case name of the unvaried body.
NOMINAL = "nominal"

#: Whose model the controller uses on a varied body (:func:`closed_loop_run`): the varied body's
#: own, or the nominal subject's (the controller does not know the body changed).
CONTROLLER_MODELS = ("varied", "nominal")

#: Integrator steps allowed per 1 ms control tick in a sweep's closed loop (a healthy run takes
#: 1-10): a varied body whose run creeps on in tiny steps ends "integration_failed" within about
#: a second of wall time instead of a minute (seen: thigh_shank -30% with the nominal tendons, 49-113
#: s to blow up at t = 4e-4 s).
MAX_STEPS_PER_TICK = 10_000

#: Swing-leg (hip flexion, knee angle) [rad] tried in turn for a varied body's single-leg pose
#: until its foot is 10 cm up: :func:`neuromech.balance.single_leg_pose`'s default first, then the
#: hip flexed more, then the knee (-2.0 rad is 115 deg of the knee's 120).
SWING_LEG_POSES = ((0.7, -1.5), (0.8, -1.5), (0.9, -1.5), (1.0, -1.5), (1.0, -1.8), (1.0, -2.0))


def _check_controller_model(controller_model: str) -> None:
    if controller_model not in CONTROLLER_MODELS:
        raise ValueError(
            f"controller_model must be one of {CONTROLLER_MODELS}, got {controller_model!r}"
        )


def anchored_surrogate(surrogate: Surrogate, setup: balance.BalanceSetup) -> Surrogate:
    """A copy of ``surrogate`` whose intercepts b0 put each output (the swing-foot and torso
    task points of :data:`neuromech.experiment.TASK_POINTS`, ``swing_foot_x`` ... ``torso_z``) at
    ``setup``'s starting position for its starting CoM: the nominal subject's response surfaces
    as displacements from where this body stands. A varied body's single-leg pose puts its torso
    and swing foot elsewhere than the nominal body's; unanchored, the surfaces would first pull
    them to the nominal positions."""
    from .experiment import TASK_POINTS

    points = {"swing_foot": TASK_POINTS["swing foot"], "torso": TASK_POINTS["torso"]}
    want = {f"{t}_{a}" for t in points for a in "xyz"}
    other = [o for o in surrogate.outputs if o not in want]
    if other or tuple(surrogate.inputs) != ("com_x", "com_z"):
        raise ValueError(
            f"anchored_surrogate: a surrogate of (com_x, com_z) with outputs among {sorted(want)} "
            f"is expected; got inputs {tuple(surrogate.inputs)}, other outputs {other}"
        )
    model, q0 = setup.model, setup.q0
    com = np.asarray(model.center_of_mass(q0))
    b = np.array(surrogate.coefficients, dtype=float)
    y0 = surrogate.evaluate(com[0], com[2])
    for i, name in enumerate(surrogate.outputs):
        task, axis = name.rsplit("_", 1)
        body, station = points[task]
        p = np.asarray(model.station_position(q0, body, np.asarray(station, dtype=float)))
        b[i, 0] += p["xyz".index(axis)] - y0[i]
    return replace(surrogate, coefficients=b)


def closed_loop_case(parameter: str, level: float, **kwargs: Any) -> dict[str, Any]:
    """The sweep's case function: :func:`closed_loop_run`'s row."""
    return closed_loop_run(parameter, level, **kwargs)[0]


def com_trace(parameter: str, level: float, **kwargs: Any) -> pd.DataFrame:
    """:func:`closed_loop_run`'s CoM trace (the nominal body's is the sweep's reference)."""
    return closed_loop_run(parameter, level, **kwargs)[1]


def closed_loop_run(
    parameter: str,
    level: float,
    *,
    subject: balance.Subject,
    translation: float,
    onset: float,
    duration: float,
    config: balance.BalanceConfig,
    surrogate: Surrogate,
    muscle_driven: bool = True,
    anchor: bool = True,
    fit_tendons: bool = True,
    reference: pd.DataFrame | None = None,
    integration: Mapping[str, Any] | None = None,
    controller_model: str = "varied",
    forward_forces: bool = True,
) -> tuple[dict[str, Any], pd.DataFrame]:
    """One closed loop on the subject's body varied by ``parameter`` (a key of
    :data:`neuromech.default_model.VARIATIONS`, or ``"nominal"``) at ``level``, under ``config``
    with ``surrogate``'s references (``anchor``: :func:`anchored_surrogate` to the varied body's
    start), the platform translating ``translation`` [m] at ``onset`` [s], for ``duration`` [s]
    (``muscle_driven``: the 92 muscles by static optimization, else joint torques;
    ``forward_forces``: that optimization of the forward muscles' own forces,
    :func:`neuromech.balance.muscle_allocation`'s; ``fit_tendons``: the tendon slack lengths
    fitted to the varied bones, the default model's
    ``tendon_slack="mid_range_varied"``, as a body with other bones would have; else the
    nominal body's tendons, which e.g. ``thigh_shank`` leaves unfit).

    Returns (the row's outputs, see the module's docstring; the CoM displacement relative to the
    support foot: ``x``, ``z``, ``distance`` [m], :func:`neuromech.experiment.displacements`, time
    from the onset [s]). ``reference``: the nominal body's CoM trace, against which the row gives
    ``com_rms_vs_nominal_m`` and ``com_max_vs_nominal_m`` (ground plane, over the times both runs
    cover). ``controller_model`` (:data:`CONTROLLER_MODELS`): ``"varied"``, the controller, its
    surrogate anchoring and its static optimization use the varied body's model (the subject's
    model was made for this body); ``"nominal"``, they use the nominal subject's model on the
    varied plant (:func:`neuromech.balance.controller_view`: a controller that does not know the
    body changed; its tendons are the nominal ones), the row's ``controller_model``."""
    _check_controller_model(controller_model)
    overrides = None if parameter == NOMINAL else {"variations": {parameter: float(level)}}
    # The swing leg as in the experiment; a shorter leg lifts its foot less: then the hip and the
    # knee flex more until the foot is 10 cm up, as a subject would do.
    for hip, knee in SWING_LEG_POSES:
        try:
            setup = balance.single_leg_setup(
                subject,
                translation=translation,
                onset=onset,
                overrides=overrides,
                tendon_slack="mid_range_varied" if fit_tendons else "mid_range",
                hip_flexion_l=hip,
                knee_angle_l=knee,
            )
            break
        except ValueError as e:
            if "above the platform" not in str(e) or (hip, knee) == SWING_LEG_POSES[-1]:
                raise
    # What the controller knows of the body: the varied body's model or the nominal subject's.
    view = setup
    if controller_model == "nominal" and parameter != NOMINAL:
        view = balance.controller_view(setup, balance.subject_model(subject))
    if anchor:
        surrogate = anchored_surrogate(surrogate, view)
    alloc = (
        balance.muscle_allocation(view.model, passive=True, forward_forces=forward_forces)
        if muscle_driven
        else None
    )
    ctrl = balance.make_controller(view, config, surrogate=surrogate, allocation=alloc)
    from .experiment import MUSCLE_DRIVEN, displacements

    run = balance.run(
        setup,
        ctrl,
        duration=duration,
        record_every=10,
        **{
            "max_steps_per_tick": MAX_STEPS_PER_TICK,
            **balance.closed_loop_integration(muscle_driven, integration),
        },
        **(MUSCLE_DRIVEN if muscle_driven else {}),
    )
    exc = balance.com_excursion(run, setup)
    q = run.data.set_index("time")[list(setup.model.coordinate_names)]
    trace, _ = displacements(setup.model, q, onset)
    row = {
        "controller_model": controller_model,
        "completed": run.status == "completed",
        "loop_status": run.status,
        "end_time_s": float(run.end_time),
        "total_mass_kg": float(setup.model.total_mass),
        "swing_hip_flexion_rad": hip,
        "swing_knee_angle_rad": knee,
        "max_com_excursion_m": exc["max"],
        "com_height_drop_m": exc["height_drop"],
        "min_cop_margin_m": balance.support_margin(run)["min_margin"],
    }
    if reference is not None:
        t = np.asarray(trace.index, dtype=float)
        tr = np.asarray(reference.index, dtype=float)
        both = (t >= tr[0]) & (t <= tr[-1])
        dx = trace.x.to_numpy()[both] - np.interp(t[both], tr, reference.x.to_numpy())
        dz = trace.z.to_numpy()[both] - np.interp(t[both], tr, reference.z.to_numpy())
        dist = np.hypot(dx, dz)
        row["com_rms_vs_nominal_m"] = float(np.sqrt(np.mean(dist**2))) if dist.size else np.nan
        row["com_max_vs_nominal_m"] = float(dist.max()) if dist.size else np.nan
    if alloc is not None:
        row["so_failures"] = int(alloc.failures)
        row["max_reserve_Nm"] = float(alloc.max_reserve)
    return row, trace


@dataclass
class RobustnessResult:
    """What :func:`run_robustness` made: the sweep ``table`` (one row per case), the nominal
    trial's ``surrogate``, and the paths written (``files``: name -> path)."""

    table: pd.DataFrame
    surrogate: Surrogate
    files: dict[str, Path] = field(default_factory=dict)


def run_robustness(
    out_dir: str | os.PathLike,
    *,
    subject: balance.Subject = balance.SUBJECT_1,
    translation: float = 0.06,
    variations: Sequence[str] | None = None,
    levels: Sequence[float] = DEFAULT_LEVELS,
    onset: float = 0.5,
    after: float = 2.0,
    muscle_driven: bool = True,
    fit_tendons: bool = True,
    controller_model: str = "varied",
    forward_forces: bool = True,
    config: balance.BalanceConfig | None = None,
    seed: int = 0,
    executor: Any = "process",
    max_workers: int | None = None,
    resume: bool = False,
    figures: bool = True,
    progress: Callable[[str], None] | None = print,
) -> RobustnessResult:
    """The robustness sweep (see the module's docstring) into ``out_dir``.

    Args:
        translation: the platform translation [m] (> 0 anterior).
        config: the controller of the nominal reference trial and of every closed loop (default:
            the experiment's for the translation, :func:`neuromech.experiment.default_config`;
            e.g. :func:`neuromech.config.read_config` of a TOML file).
        variations: names of :data:`neuromech.default_model.VARIATIONS` (default: all).
        levels: the fractions each variation takes (e.g. -0.3 for -30%), none of them 0.
        onset, after: the perturbation onset [s] and the run's length after it [s].
        muscle_driven: the 92 muscles driven by static optimization (else joint torques).
        forward_forces: static optimization of the forward muscles' own forces (False:
            OpenSim's force at full activation per unit activation; see
            :func:`neuromech.balance.muscle_allocation`).
        fit_tendons: fit each varied body's tendon slack lengths to its bones (see
            :func:`closed_loop_run`).
        controller_model: ``"varied"`` (the controller and its static optimization on each
            varied body's own model) or ``"nominal"`` (on the nominal subject's model: the
            controller does not know the body changed); see :func:`closed_loop_run`.
        seed: the nominal reference trial's random seed.
        executor, max_workers: as :func:`neuromech.sweep.run_sweep` (a pool, a Dask Client or
            a scheduler address).
        resume: reuse the closed loops that ``out_dir/robustness.csv`` holds from an earlier,
            interrupted run with the same settings (the trial and surrogate are made again, the
            same, and identify the settings).

    Raises:
        ValueError: unknown variations, a zero or non-finite level, no levels.
    """
    from . import config as _config
    from .default_model import VARIATIONS
    from .experiment import default_config, default_surrogate_fit, fit_trial_surrogate

    names = list(VARIATIONS) if variations is None else list(variations)
    unknown = [v for v in names if v not in VARIATIONS]
    if unknown:
        raise ValueError(f"unknown variations {unknown}; known: {sorted(VARIATIONS)}")
    _check_controller_model(controller_model)
    levels = [float(x) for x in levels]
    if not levels or not all(np.isfinite(x) and x != 0.0 for x in levels):
        raise ValueError(f"levels must be finite and non-zero fractions; got {levels}")
    say = progress or (lambda line: None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if config is not None and not isinstance(config, balance.BalanceConfig):
        raise TypeError(
            f"config must be a neuromech.balance.BalanceConfig, got {type(config).__name__}"
        )
    cfg = default_config(translation) if config is None else config
    _config.write_config(
        cfg,
        out / "controller.toml",
        header="the controller configuration of this sweep (neuromech sweep --config reads it)",
    )
    # The nominal subject's reference trial and its surrogates.
    say(f"robustness: nominal reference trial ({translation * 100:+g} cm, seed {seed})")
    tr = reference_trials.generate_trial(
        out / "trials",
        "nominal",
        subject=subject,
        translation=translation,
        seed=seed,
        onset_range=(onset, onset),
        after=after,
        config=cfg,
    )
    if tr.status != "completed":
        raise RuntimeError(
            f"the nominal reference trial ended '{tr.status}' at {tr.end_time:.2f} s"
            + (f" ({tr.message})" if tr.message else "")
        )
    nominal = balance.single_leg_setup(subject)
    q = reference_trials.read_trial(nominal.model, tr.kinematics)
    s, _ = fit_trial_surrogate(
        nominal.model,
        q,
        {"trial": "nominal", "translation": translation},
        **default_surrogate_fit(translation),
    )
    s.save(out / "surrogate.json")
    files = {"config": out / "controller.toml", "surrogate": out / "surrogate.json"}
    base = {
        "subject": subject,
        "translation": translation,
        "onset": onset,
        "duration": onset + after,
        "config": cfg,
        "surrogate": s,
        "muscle_driven": muscle_driven,
        "forward_forces": forward_forces,
        "fit_tendons": fit_tendons,
        "controller_model": controller_model,
    }
    # The nominal body's closed loop here first: its CoM trace is every row's reference (the
    # sweep's nominal row, rerun in a worker, then differs from it by 0).
    say("robustness: nominal closed loop (the reference of every row)")
    base["reference"] = com_trace(NOMINAL, 0.0, **base)
    cases = [{"parameter": NOMINAL, "level": 0.0}]
    cases += sweep.one_at_a_time({v: levels for v in names})
    say(
        f"robustness: {len(cases)} closed loops ({len(names)} variations x {len(levels)} + nominal)"
    )
    res = sweep.run_sweep(
        closed_loop_case,
        cases,
        common=base,
        executor=executor,
        max_workers=max_workers,
        out=out / "robustness.csv",
        resume=resume,
        progress=say,
        describe=lambda c: f"{c['parameter']} {c['level']:+g}",
    )
    tables.write_table(
        res,
        out / "robustness",
        caption="Robustness to body-model errors: the nominal subject's surrogates on varied "
        "bodies, the controller on "
        + ("the nominal model" if controller_model == "nominal" else "each body's own model"),
        floatfmt=".4g",
    )
    files["table"] = out / "robustness.csv"
    result = RobustnessResult(table=res, surrogate=s, files=files)
    if figures and "completed" in res.columns:
        from .plots import robustness_figure

        fig = robustness_figure(res)
        fig.savefig(out / "robustness.png", dpi=110)
        files["figure"] = out / "robustness.png"
    elif figures:
        say("robustness: no figure (no closed loop returned its outcome; see the error column)")
    ok = int(res["completed"].eq(True).sum()) if "completed" in res.columns else 0
    say(f"robustness: {ok} of {len(res)} closed loops completed; wrote {out}")
    return result
