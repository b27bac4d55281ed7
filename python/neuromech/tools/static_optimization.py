"""Static optimization of a trial, with OpenSim's StaticOptimization objective and constraints.

Per frame: minimize sum_i a_i^2 over muscle activations and reserve/residual actuator controls,
subject to  R(q)^T (a * F_opt) + sum_k c_k G_k(q) = tau_ID(q, qdot, qddot, F_ext)  and the control
bounds (muscles: min_control or minimum_activation .. max_control, as OpenSim). F_opt is the maximum isometric force, or with muscle physiology the active
fiber force along the tendon at full activation with a rigid tendon (OpenSim's
calcInextensibleTendonActiveFiberForce); G_k are the actuators' generalized forces per unit control.
The exactly quadratic problem is solved in C++ (BoundedQP, warm started); every frame's status,
KKT multipliers and unmet coordinates are reported, never hidden.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .. import _core
from ..models import load_model
from .inverse_dynamics import MUSCLE_TYPES, coordinate_splines

__all__ = [
    "Actuator",
    "max_isometric_forces",
    "muscle_control_bounds",
    "read_actuators",
    "run_static_optimization",
]


@dataclass
class Actuator:
    """A reserve or residual actuator (OpenSim CoordinateActuator, PointActuator, TorqueActuator)."""

    name: str
    kind: str
    optimal_force: float
    min_control: float = -np.inf
    max_control: float = np.inf
    coordinate: str = ""
    body: str = ""
    body_b: str = ""
    point: np.ndarray | None = None
    point_is_global: bool = False
    direction: np.ndarray | None = None
    force_is_global: bool = True

    def generalized_force(self, model: _core.Model, q: np.ndarray) -> np.ndarray:
        """Generalized force per unit control at pose q [nu]."""
        g = np.zeros(model.nu)
        if self.kind == "CoordinateActuator":
            g[model.coordinate_index(self.coordinate)] = self.optimal_force
            return g
        if self.kind == "PointActuator":
            X = model.body_transform(q, self.body)
            p = self.point if not self.point_is_global else X[:3, :3].T @ (self.point - X[:3, 3])
            d = self.direction if self.force_is_global else X[:3, :3] @ self.direction
            return self.optimal_force * model.station_jacobian(q, self.body, p).T @ d
        # TorqueActuator: +axis on body A, -axis on body B.
        XA = model.body_transform(q, self.body)
        axis = self.direction if self.force_is_global else XA[:3, :3] @ self.direction
        g = model.frame_jacobian(q, self.body)[:3].T @ axis
        if self.body_b and self.body_b != "ground":
            g -= model.frame_jacobian(q, self.body_b)[:3].T @ axis
        return self.optimal_force * g


def _vec(text: str | None, where: str) -> np.ndarray:
    try:
        v = np.array([float(x) for x in (text or "").split()])
    except ValueError as e:
        raise ValueError(f"{where}: expected 3 numbers, found '{text}'") from e
    if v.size != 3:
        raise ValueError(f"{where}: expected 3 numbers, found '{text}'")
    return v


def read_actuators(path: str | os.PathLike) -> list[Actuator]:
    """Reads the actuators of an OpenSim ForceSet file (e.g. gait10dof_Reserve_Actuators.xml)."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise ValueError(f"{path}: XML parse error: {e}") from e
    out = []
    # Only the set's members (<objects>), not the templates under <defaults>.
    members = [el for objs in root.iter("objects") for el in objs]
    for el in members:
        if el.tag not in ("CoordinateActuator", "PointActuator", "TorqueActuator"):
            continue
        name = el.get("name", "")
        where = f"{path}: {el.tag} '{name}'"
        if (el.findtext("isDisabled") or "false").strip() == "true":
            continue

        def num(tag: str, default: float, el: ET.Element = el) -> float:
            t = (el.findtext(tag) or "").strip()
            return float(t.replace("Inf", "inf")) if t else default

        a = Actuator(
            name=name,
            kind=el.tag,
            optimal_force=num("optimal_force", 1.0),
            min_control=num("min_control", -np.inf),
            max_control=num("max_control", np.inf),
        )
        if el.tag == "CoordinateActuator":
            a.coordinate = (el.findtext("coordinate") or "").strip()
            if not a.coordinate:
                raise ValueError(f"{where} names no coordinate")
        elif el.tag == "PointActuator":
            a.body = (el.findtext("body") or "").strip()
            a.point = _vec(el.findtext("point"), where + " <point>")
            a.direction = _vec(el.findtext("direction"), where + " <direction>")
            a.point_is_global = (el.findtext("point_is_global") or "false").strip() == "true"
            a.force_is_global = (el.findtext("force_is_global") or "false").strip() == "true"
        else:
            a.body = (el.findtext("bodyA") or "").strip()
            a.body_b = (el.findtext("bodyB") or "").strip()
            a.direction = _vec(el.findtext("axis"), where + " <axis>")
            a.force_is_global = (el.findtext("torque_is_global") or "true").strip() == "true"
        out.append(a)
    return out


def _tag(xml: str, tag: str) -> float | None:
    m = re.search(rf"<{tag}>\s*([^<\s]+)\s*</{tag}>", xml)
    return None if m is None else float(m.group(1).replace("Inf", "inf"))


def muscle_control_bounds(model: _core.Model) -> dict[str, tuple[float, float]]:
    """Activation bounds OpenSim's StaticOptimization uses: [min_control, max_control], where
    Thelen2003Muscle and Millard2012EquilibriumMuscle set min_control to minimum_activation
    (default 0.01); otherwise 0 and 1 unless the file says."""
    out = {}
    for f in model.spec.forces:
        if f.type not in MUSCLE_TYPES:
            continue
        lo = _tag(f.xml, "min_control")
        if f.type in ("Thelen2003Muscle", "Millard2012EquilibriumMuscle"):
            lo = _tag(f.xml, "minimum_activation")
            lo = 0.01 if lo is None else lo
        hi = _tag(f.xml, "max_control")
        out[f.name] = (0.0 if lo is None else lo, 1.0 if hi is None else hi)
    return out


def max_isometric_forces(model: _core.Model) -> dict[str, float]:
    """Maximum isometric force [N] of every muscle of the model, by name."""
    out = {}
    for f in model.spec.forces:
        if f.type not in MUSCLE_TYPES:
            continue
        m = re.search(r"<max_isometric_force>\s*([^<\s]+)\s*</max_isometric_force>", f.xml)
        if m is None:
            raise ValueError(
                f"{model.spec.source_file}:{f.line}: muscle '{f.name}' has no max_isometric_force"
            )
        v = float(m.group(1))
        if not v > 0:
            raise ValueError(
                f"{model.spec.source_file}:{f.line}: muscle '{f.name}' has max_isometric_force {v}"
            )
        out[f.name] = v
    return out


ForceModel = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def run_static_optimization(
    model: _core.Model | str | os.PathLike,
    coordinates: pd.DataFrame | str | os.PathLike,
    *,
    external_loads: str | os.PathLike | None = None,
    actuators: list[Actuator] | str | os.PathLike | None = None,
    lowpass_hz: float | None = None,
    time_range: tuple[float, float] | None = None,
    optimal_force: ForceModel | None = None,
    in_degrees: bool | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Activations (and actuator controls), forces and a per-frame report.

    Args:
        optimal_force: muscle force per unit activation, f(q, u, lengths, speeds) -> [muscles];
            default: the maximum isometric force (OpenSim's use_muscle_physiology=false).

    Returns:
        (activations, forces, report): activations/controls and forces [N or N m] per actuator,
        indexed by time; the report has status, iterations, the joint-torque residual
        max |R^T F - tau| [N m] and the coordinates the actuators could not balance.
    """
    if not isinstance(model, _core.Model):
        model = load_model(model)
    if isinstance(actuators, (str, os.PathLike)):
        actuators = read_actuators(actuators)
    actuators = list(actuators or [])
    paths = _core.PathSet(model)
    fmax = max_isometric_forces(model)
    muscles = [n for n in paths.names if n in fmax]
    if len(muscles) != len(fmax):
        raise ValueError(f"model '{model.name}': some muscles have no path")
    rows = [paths.names.index(n) for n in muscles]
    F0 = np.array([fmax[n] for n in muscles])
    spline, idx, frames, src, knots = coordinate_splines(
        model,
        coordinates,
        lowpass_hz=lowpass_hz,
        time_range=time_range,
        in_degrees=in_degrees,
        return_knots=True,
    )
    # As OpenSim's AnalyzeTool + StaticOptimization: speeds are the q-spline's derivative at the
    # samples; accelerations the derivative of a second quintic spline through those speeds.
    speed_spline = _core.SmoothingSpline(5, knots, np.array([spline(t, 1) for t in knots]), 0.0)
    loads = None
    if external_loads is not None:
        spec = _core.read_external_loads(os.fspath(external_loads))
        loads = _core.ExternalLoads(model, spec, _core.read_storage(spec.resolved_data_file))
    nm, na, nu = len(muscles), len(actuators), model.nu
    qp = _core.BoundedQP(nu, nm + na)
    w = np.ones(nm + na)
    bounds = muscle_control_bounds(model)
    lo = np.concatenate([[bounds[n][0] for n in muscles], [a.min_control for a in actuators]])
    hi = np.concatenate([[bounds[n][1] for n in muscles], [a.max_control for a in actuators]])
    q = np.array(model.default_q, dtype=float)
    u = np.zeros(nu)
    qdd = np.zeros(nu)
    acts, forces, report = [], [], []
    names = list(model.coordinate_names)
    for tk in frames:
        q[idx], u[idx], qdd[idx] = spline(tk, 0), spline(tk, 1), speed_spline(tk, 1)
        bf = loads.body_forces(model, q, tk) if loads is not None else None
        tau = model.inverse_dynamics(q, u, qdd, bf)
        R = paths.moment_arms(model, q)[rows]  # (muscles, nu)
        fopt = (
            F0
            if optimal_force is None
            else np.asarray(
                optimal_force(q, u, paths.lengths(model, q)[rows], paths.speeds(model, q, u)[rows]),
                float,
            )
        )
        A = np.empty((nu, nm + na))
        A[:, :nm] = R.T * fopt
        for k, a in enumerate(actuators):
            A[:, nm + k] = a.generalized_force(model, q)
        x, res = qp.solve(A, tau, w, lo, hi)
        resid = A @ x - tau
        unmet = [names[i] for i in res.unmet_rows]
        acts.append(x)
        forces.append(
            np.concatenate([x[:nm] * fopt, x[nm:] * [a.optimal_force for a in actuators]])
        )
        report.append(
            (
                str(res.status).split(".")[-1],
                res.iterations,
                float(np.abs(resid).max()),
                ", ".join(unmet),
            )
        )
    cols = muscles + [a.name for a in actuators]
    index = pd.Index(frames, name="time")
    act = pd.DataFrame(np.array(acts), columns=cols, index=index)
    frc = pd.DataFrame(np.array(forces), columns=cols, index=index)
    rep = pd.DataFrame(
        report,
        columns=["status", "iterations", "torque_residual", "unmet_coordinates"],
        index=index,
    )
    for df in (act, frc):
        df.attrs.update(source=src, in_degrees=False)
    return act, frc, rep
