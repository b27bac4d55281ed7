"""Open-loop forward simulation of a muscle-driven model, as OpenSim's ForwardTool runs it.

Excitations come from an OpenSim ControlSet (the controls ``.xml`` that ForwardTool's
ControlSetController reads, e.g. ``*_StaticOptimization_controls.xml``: ControlLinear nodes,
linear interpolation and extrapolation as OpenSim's ControlLinear), from a callable ``e(t)``, or
are constant per muscle. The initial state comes from an OpenSim states ``.sto`` (4.x names such
as ``/jointset/r_shoulder/r_shoulder_elev/value`` or ``/forceset/TRIlong/fiber_length``, or 3.x
names such as ``r_shoulder_elev_u`` and ``TRIlong.activation``), a DataFrame, an array, or the
model's default state with the muscles at equilibrium. The C++ core integrates
``x' = f(t, x, e(t))`` (Dormand-Prince 5(4); ``neuromech.MuscleDrivenModel.derivative``) and
records the states at the report times.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .. import _core
from ..models import load_model

__all__ = ["run_forward"]

Controls = (
    str
    | os.PathLike
    | _core.ControlSet
    | Callable[[float], np.ndarray]
    | Mapping[str, float]
    | np.ndarray
    | float
)


def _model(model_or_path: _core.Model | str | os.PathLike) -> _core.Model:
    if isinstance(model_or_path, _core.Model):
        return model_or_path
    return load_model(model_or_path)


def _controls(controls: Controls, mdm: _core.MuscleDrivenModel):
    """A ControlSet (checked against the muscles) or a callable e(t) -> [num_muscles]."""
    if isinstance(controls, (str, os.PathLike)):
        path = Path(controls)
        if not path.is_file():
            raise FileNotFoundError(f"controls file not found: {path}")
        if path.suffix.lower() in (".sto", ".mot"):
            controls = _control_set_from_table(_core.read_storage(os.fspath(path)))
        else:
            controls = _core.read_controls(os.fspath(path))
    if isinstance(controls, _core.ControlSet):
        mdm.uncontrolled_muscles(controls)  # raises ValueError for a control naming no muscle
        return controls
    if callable(controls):
        return lambda t: np.asarray(controls(t), dtype=float)
    names = list(mdm.muscle_names)
    if isinstance(controls, Mapping):
        unknown = [k for k in controls if k not in names]
        if unknown:
            raise ValueError(f"excitations given for {unknown}, which are not muscles of the model")
        e = np.array([float(controls.get(n, 0.0)) for n in names])
    else:
        e = np.broadcast_to(np.asarray(controls, dtype=float), (len(names),)).copy()
    return lambda t: e


def _control_set_from_table(table: _core.TimeSeriesTable) -> _core.ControlSet:
    """OpenSim's ControlSet(Storage): one ControlLinear per column, a node at every row (linear
    interpolation, extrapolation), named by the column label."""
    cs = _core.ControlSet()
    cs.name = table.name
    cs.source_file = table.source_file
    time = np.asarray(table.time, dtype=float).tolist()
    data = np.asarray(table.data, dtype=float)
    controls = []
    for j, label in enumerate(table.labels):
        c = _core.ControlLinear()
        c.name = label
        c.times = time
        c.values = data[:, j].tolist()
        controls.append(c)
    cs.controls = controls
    return cs


def _table(df: pd.DataFrame) -> _core.TimeSeriesTable:
    t = _core.TimeSeriesTable()
    t.name = str(df.attrs.get("name", "states"))
    t.labels = [str(c) for c in df.columns]
    t.time = np.asarray(df.index, dtype=float)
    t.data = np.asarray(df.to_numpy(dtype=float))
    t.in_degrees = {True: 1, False: 0}.get(df.attrs.get("in_degrees"), -1)
    t.metadata = {str(k): str(v) for k, v in df.attrs.get("metadata", {}).items()}
    return t


#: The contact force types of a model that :func:`run_forward` leaves out (a warning says so).
_CONTACT_FORCES = ("HuntCrossleyForce", "SmoothSphereHalfSpaceForce")


def run_forward(
    model_or_path: _core.Model | str | os.PathLike,
    controls: Controls,
    initial_states: str | os.PathLike | pd.DataFrame | np.ndarray | None = None,
    t_final: float = 1.0,
    *,
    t_initial: float = 0.0,
    report_interval: float = 0.01,
    report_times: np.ndarray | None = None,
    accuracy: float = 1e-5,
    min_step: float = 1e-8,
    max_step: float = 0.01,
    max_steps: int = 50_000_000,
    equilibrate: bool = False,
    allow_missing_states: bool = False,
) -> pd.DataFrame:
    """Simulates the model forward in time driven by muscle excitations.

    Args:
        model_or_path: a Model or an ``.osim`` path (its muscles drive it; other force elements
            are not simulated: its contact forces are left out with a ``UserWarning``, others
            are named by :func:`neuromech.load_model`'s warnings).
        controls: an OpenSim ControlSet ``.xml`` path or ``ControlSet`` (controls named
            ``<muscle>`` or ``<muscle>.excitation``; muscles without one get excitation 0), a
            controls ``.sto`` (one column per control, linear between rows, as OpenSim's
            ControlSet(Storage)), a
            callable ``e(t)`` returning one excitation per muscle, a mapping muscle -> constant
            excitation (others 0), or a constant (scalar or per-muscle array).
        initial_states: an OpenSim states ``.sto`` or DataFrame (row at the latest time <=
            ``t_initial``, as ForwardTool), a state vector [num_states], or None: the model's
            default state with the muscles' fiber states at equilibrium.
        t_final: end time [s], > t_initial.
        report_interval: spacing [s] of the recorded states (ignored when ``report_times``).
        report_times: explicit increasing times [s] (>= t_initial) to record at.
        accuracy: relative tolerance of the integrator (ForwardTool's
            integrator_error_tolerance, 1e-5 by default); the absolute tolerance is 1e-3 of it.
        min_step, max_step, max_steps: integrator limits [s].
        equilibrate: put the fiber states at the fiber-tendon equilibrium at the initial state
            (ForwardTool's solve_for_equilibrium_for_auxiliary_states).
        allow_missing_states: states with no column keep the model's default value (their names
            are in ``df.attrs["defaulted_states"]``) instead of raising.

    Returns:
        DataFrame indexed by time [s] with one column per state, OpenSim 4.x names
        (``/jointset/<joint>/<coordinate>/value`` in rad or m, ``.../speed``,
        ``/forceset/<muscle>/activation``, ``/forceset/<muscle>/fiber_length`` in m). attrs:
        ``integrator`` (step counts), ``legacy_names`` (3.x names of the columns).

    Raises:
        ValueError: bad inputs (a control naming no muscle, a states table without a column for
            a state, t_final <= t_initial, wrong sizes).
        FileNotFoundError: a file does not exist.
        neuromech.SimulationError: the integration failed or blew up (``.time``, ``.quantity``).
    """
    model = _model(model_or_path)
    contact = [f for f in model.spec.forces if f.type in _CONTACT_FORCES]
    if contact:
        names = ", ".join(f"{f.type} '{f.name}'" for f in contact[:4])
        warnings.warn(
            f"run_forward applies the muscles only: the model's {len(contact)} contact "
            f"force(s) ({names}{', ...' if len(contact) > 4 else ''}) are left out, which "
            "OpenSim's ForwardTool applies; neuromech.simulate(..., contact=...) applies them",
            UserWarning,
            stacklevel=2,
        )
    mdm = _core.MuscleDrivenModel(model)
    t_initial = float(t_initial)
    t_final = float(t_final)
    if not np.isfinite(t_final) or not t_final > t_initial:
        raise ValueError(f"t_final must be after t_initial = {t_initial} s, got {t_final} s")
    if report_times is None:
        times = _core.uniform_report_times(t_initial, t_final, float(report_interval))
    else:
        times = [float(t) for t in np.asarray(report_times, dtype=float).ravel()]
    ctrl = _controls(controls, mdm)
    defaulted: list[str] = []
    if initial_states is None:
        x0 = mdm.default_state()
        equilibrate = True
    elif isinstance(initial_states, np.ndarray):
        x0 = np.asarray(initial_states, dtype=float).copy()
        if x0.shape != (mdm.num_states,):
            raise ValueError(f"initial state has shape {x0.shape}; expected ({mdm.num_states},)")
    else:
        if isinstance(initial_states, pd.DataFrame):
            table = _table(initial_states)
        else:
            path = Path(initial_states)
            if not path.is_file():
                raise FileNotFoundError(f"initial states file not found: {path}")
            table = _core.read_storage(os.fspath(path))
        x0, defaulted = mdm.initial_state(table, t_initial, allow_missing_states)
    if equilibrate:
        e0 = (
            np.asarray(ctrl(t_initial), dtype=float)
            if callable(ctrl)
            else np.array([_control_at(ctrl, n, t_initial) for n in mdm.muscle_names])
        )
        x0 = mdm.equilibrate(x0, e0)
    s = _core.IntegratorSettings()
    s.accuracy = float(accuracy)
    s.absolute_tolerance = 1e-3 * float(accuracy)
    s.min_step = float(min_step)
    s.max_step = float(max_step)
    s.initial_step = min(1e-4, float(max_step))
    s.max_steps = int(max_steps)
    table, stats = mdm.simulate(ctrl, t_initial, x0, times, s)
    df = pd.DataFrame(
        np.asarray(table.data),
        columns=list(table.labels),
        index=pd.Index(np.asarray(table.time), name="time"),
    )
    df.attrs.update(
        name="states",
        in_degrees=False,
        integrator=dict(stats),
        legacy_names=list(mdm.legacy_state_names),
        defaulted_states=list(defaulted),
    )
    return df


def _control_at(controls: _core.ControlSet, muscle: str, t: float) -> float:
    for c in controls.controls:
        if c.name in (muscle, muscle + ".excitation"):
            return c.value(t)
    return 0.0
