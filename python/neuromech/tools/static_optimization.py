"""Static optimization of a trial, with OpenSim's StaticOptimization objective and constraints.

Per frame: minimize sum_i a_i^2 over muscle activations and reserve/residual actuator controls,
subject to  R(q)^T (a * F_opt) + sum_k c_k G_k(q) = tau_ID(q, qdot, qddot, F_ext)  and the control
bounds (muscles: min_control or minimum_activation .. max_control, as OpenSim). F_opt is the
maximum isometric force, or with muscle physiology (the default, as OpenSim) the active fiber
force at full activation with a rigid tendon (OpenSim's calcInextensibleTendonActiveFiberForce);
no passive fiber force enters, as in OpenSim, whose muscles apply exactly a * F_opt. G_k are the
actuators' generalized forces per unit control. p != 2 (sum a^p) is solved by Ipopt.
The quadratic problem of a whole trial is solved in C++ (_core.StaticOptimizationTrial:
inverse dynamics, moment arms, muscle forces, actuator Jacobians and the exact BoundedQP, warm
started, allocation-free per frame); p != 2 or a custom force model runs a Python loop per frame
(Ipopt or BoundedQP). Every frame's status, KKT error and unmet coordinates are reported; an
infeasible frame is certified by bounded least squares and the result sealed as failed.
"""

from __future__ import annotations

import os
import re
import warnings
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

#: Solvers of run_static_optimization.
SOLVERS = ("qp", "ipopt")


def _kkt_error(A, x, lam, lo, hi, tol=1e-9):
    """Largest violation of the KKT conditions of min 1/2|x|^2, A x = b, lo <= x <= hi
    (stationarity on the free set, sign of the bound multipliers at active bounds)."""
    mu = A.T @ lam - x  # > 0 pushes up (upper bound active), < 0 down (lower bound active)
    at_lo = x <= lo + tol
    at_hi = x >= hi - tol
    free = ~(at_lo | at_hi)
    err = np.abs(mu[free]).max(initial=0.0)
    err = max(err, np.maximum(mu[at_lo & ~at_hi], 0.0).max(initial=0.0))
    return max(err, np.maximum(-mu[at_hi & ~at_lo], 0.0).max(initial=0.0))


def _actuator_spec(model: _core.Model, a: Actuator) -> dict:
    """The C++ StaticOptimizationTrial's description of an actuator."""

    def body(name: str) -> int:
        return -1 if name in ("", "ground") else model.body_index(name)

    return dict(
        kind=a.kind,
        optimal_force=a.optimal_force,
        coordinate=model.coordinate_index(a.coordinate) if a.kind == "CoordinateActuator" else -1,
        body=body(a.body) if a.kind != "CoordinateActuator" else -1,
        body_b=body(a.body_b) if a.kind == "TorqueActuator" else -1,
        point=np.zeros(3) if a.point is None else np.asarray(a.point, float),
        direction=np.zeros(3) if a.direction is None else np.asarray(a.direction, float),
        point_is_global=a.point_is_global,
        force_is_global=a.force_is_global,
    )


def _classify_failure(A, tau, names, status, unmet, *, x=None, bounds=None):
    """A frame the solver did not solve: the point within the bounds nearest to A x = tau
    certifies infeasibility by a positive shortfall and names the coordinates whose generalized
    force cannot be met, largest shortfall first. That point is ``x`` when the solver returned it
    (BoundedQP's bounded least squares, within 3e-8 of scipy's BVLS), else scipy's BVLS over
    ``bounds`` (lo, hi) (e.g. after an Ipopt failure)."""
    if x is None:
        from scipy.optimize import lsq_linear

        x = lsq_linear(A, tau, bounds=bounds, method="bvls", tol=1e-12).x
    short = np.abs(A @ np.asarray(x, float) - tau)
    if short.max() > 1e-6 * max(1.0, np.abs(tau).max()):
        return "infeasible", [names[i] for i in np.argsort(-short) if short[i] > 1e-6]
    return status, unmet


def run_static_optimization(
    model: _core.Model | str | os.PathLike,
    coordinates: pd.DataFrame | str | os.PathLike,
    *,
    external_loads: str | os.PathLike | None = None,
    actuators: list[Actuator] | str | os.PathLike | None = None,
    lowpass_hz: float | None = None,
    time_range: tuple[float, float] | None = None,
    use_muscle_physiology: bool = True,
    exponent: float = 2.0,
    solver: str = "qp",
    step_interval: int = 1,
    activation_bounds: dict[str, tuple[float, float]] | None = None,
    optimal_force: ForceModel | None = None,
    in_degrees: bool | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Activations (and actuator controls), forces and a per-frame report.

    Args:
        use_muscle_physiology: as OpenSim's option of that name (default true, as OpenSim):
            force per unit activation from the muscle's force-length-velocity curves with a
            rigid tendon, as OpenSim 4.6 computes it (_core.InextensibleTendonForce); false:
            the maximum isometric force.
        exponent: p of the objective sum a^p (OpenSim's activation_exponent); p != 2 needs
            solver="ipopt".
        solver: "qp" (exact dual active-set solver, p = 2) or "ipopt" (any p >= 1).
        step_interval: solve every n-th frame of the range (OpenSim's step_interval).
        activation_bounds: (min, max) per muscle name, replacing muscle_control_bounds(model)
            for the muscles named (e.g. OpenSim 3.x models whose minimum_activation is 0).
        optimal_force: muscle force per unit activation, f(q, u, lengths, speeds) -> [muscles];
            overrides use_muscle_physiology.

    Returns:
        (activations, forces, report): activations/controls and forces [N or N m] per actuator,
        indexed by time; the report has status (optimal, infeasible, iteration_limit, failed),
        iterations, the joint-torque residual max |R^T F + G c - tau| [N m], the KKT error of
        the quadratic problem (qp solver) and the coordinates the actuators could not balance.
        If any frame is not optimal, the three frames carry attrs ``failed = True`` and
        ``failed_frames`` (times) and a warning names the frames and coordinates: results are
        sealed as failed, never silently wrong.
    """
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, found '{solver}'")
    if not exponent >= 1.0:
        raise ValueError(f"exponent must be >= 1, found {exponent}")
    if exponent != 2.0 and solver == "qp":
        raise ValueError(f"exponent {exponent} != 2 needs solver='ipopt'")
    if step_interval < 1:
        raise ValueError(f"step_interval must be >= 1, found {step_interval}")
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
    physiology = None
    if use_muscle_physiology and optimal_force is None and muscles:
        mset = _core.MuscleSet(model)
        missing = [n for n in muscles if n not in mset.names]
        if missing:
            raise ValueError(f"model '{model.name}': no muscle model for {missing}")
        order = [mset.index(n) for n in muscles]
        physiology = _core.InextensibleTendonForce(mset)
    spline, idx, frames, src, knots = coordinate_splines(
        model,
        coordinates,
        lowpass_hz=lowpass_hz,
        time_range=time_range,
        in_degrees=in_degrees,
        return_knots=True,
    )
    frames = frames[::step_interval]
    # As OpenSim's AnalyzeTool + StaticOptimization: speeds are the q-spline's derivative at the
    # samples; accelerations the derivative of a second quintic spline through those speeds.
    speed_spline = _core.SmoothingSpline(5, knots, np.array([spline(t, 1) for t in knots]), 0.0)
    loads = None
    if external_loads is not None:
        spec = _core.read_external_loads(os.fspath(external_loads))
        loads = _core.ExternalLoads(model, spec, _core.read_storage(spec.resolved_data_file))
    nm, na, nu = len(muscles), len(actuators), model.nu
    if solver == "qp":
        qp = _core.BoundedQP(nu, nm + na)
    else:
        qp = _core.StaticOptimizationIpopt(nu, nm + na, exponent=exponent)
    w = np.ones(nm + na)
    bounds = muscle_control_bounds(model)
    for name, b in (activation_bounds or {}).items():
        if name not in bounds:
            raise ValueError(f"activation_bounds: '{name}' is not a muscle of model '{model.name}'")
        if not b[0] <= b[1]:
            raise ValueError(f"activation_bounds: '{name}' has min {b[0]} > max {b[1]}")
        bounds[name] = (float(b[0]), float(b[1]))
    lo = np.concatenate([[bounds[n][0] for n in muscles], [a.min_control for a in actuators]])
    hi = np.concatenate([[bounds[n][1] for n in muscles], [a.max_control for a in actuators]])
    q = np.array(model.default_q, dtype=float)
    u = np.zeros(nu)
    qdd = np.zeros(nu)
    x = np.clip(np.zeros(nm + na), lo, hi)
    acts, forces, report = [], [], []
    names = list(model.coordinate_names)
    seconds = np.nan
    frame_seconds = None
    if solver == "qp" and optimal_force is None:
        # The whole trial in C++ (StaticOptimizationTrial), allocation-free per frame.
        nf = len(frames)
        Q = np.tile(q, (nf, 1))
        U = np.zeros((nf, nu))
        QDD = np.zeros((nf, nu))
        for k, tk in enumerate(frames):
            Q[k, idx], U[k, idx], QDD[k, idx] = spline(tk, 0), spline(tk, 1), speed_spline(tk, 1)
        trial = _core.StaticOptimizationTrial(
            model,
            paths,
            rows,
            F0,
            mset if physiology is not None else None,
            order if physiology is not None else [],
            [_actuator_spec(model, a) for a in actuators],
            lo,
            hi,
        )
        out = trial.solve(np.asarray(frames, float), Q, U, QDD, loads)
        seconds = out["seconds"]
        frame_seconds = np.asarray(out["frame_seconds"])
        labels = np.array(["optimal", "infeasible", "iteration_limit"])[out["status"]]
        for k in range(nf):
            status, unmet = str(labels[k]), []
            if status != "optimal":
                A, tau = out["failed"][k]
                status, unmet = _classify_failure(A, tau, names, status, unmet, x=out["x"][k])
            kkt = out["kkt_error"][k] if status == "optimal" else np.nan
            report.append(
                (
                    status,
                    int(out["iterations"][k]),
                    float(out["torque_residual"][k]),
                    kkt,
                    ", ".join(unmet),
                )
            )
        acts, forces = list(out["x"]), list(out["forces"])
    else:
        for tk in frames:
            q[idx], u[idx], qdd[idx] = spline(tk, 0), spline(tk, 1), speed_spline(tk, 1)
            bf = loads.body_forces(model, q, tk) if loads is not None else None
            tau = model.inverse_dynamics(q, u, qdd, bf)
            R = paths.moment_arms(model, q)[rows]  # (muscles, nu)
            if optimal_force is not None:
                fopt = np.asarray(
                    optimal_force(
                        q, u, paths.lengths(model, q)[rows], paths.speeds(model, q, u)[rows]
                    ),
                    float,
                )
            elif physiology is not None:
                lmt = np.full(len(mset.names), 1.0)
                vmt = np.zeros(len(mset.names))
                lmt[order] = paths.lengths(model, q)[rows]
                vmt[order] = paths.speeds(model, q, u)[rows]
                fopt = physiology.calc(lmt, vmt)[order]
            else:
                fopt = F0
            A = np.empty((nu, nm + na))
            A[:, :nm] = R.T * fopt
            for k, a in enumerate(actuators):
                A[:, nm + k] = a.generalized_force(model, q)
            kkt = np.nan
            if solver == "qp":
                x, res = qp.solve(A, tau, w, lo, hi)
                status = str(res.status).split(".")[-1]
                unmet = [names[i] for i in res.unmet_rows]
                if status == "optimal":
                    kkt = _kkt_error(A, x, qp.multipliers, lo, hi)
            else:
                x, res = qp.solve(A, tau, w, lo, hi, x)
                status = str(res.status).split(".")[-1]
                r = np.abs(A @ x - tau)
                unmet = (
                    [] if status == "optimal" else [names[i] for i in np.argsort(-r) if r[i] > 1e-6]
                )
            if status != "optimal":
                nearest = x if solver == "qp" else None
                status, unmet = _classify_failure(
                    A, tau, names, status, unmet, x=nearest, bounds=(lo, hi)
                )
            resid = A @ x - tau
            acts.append(x)
            forces.append(
                np.concatenate([x[:nm] * fopt, x[nm:] * [a.optimal_force for a in actuators]])
            )
            report.append(
                (status, res.iterations, float(np.abs(resid).max()), kkt, ", ".join(unmet))
            )
    cols = muscles + [a.name for a in actuators]
    index = pd.Index(frames, name="time")
    act = pd.DataFrame(np.array(acts).reshape(len(frames), nm + na), columns=cols, index=index)
    frc = pd.DataFrame(np.array(forces).reshape(len(frames), nm + na), columns=cols, index=index)
    rep = pd.DataFrame(
        report,
        columns=["status", "iterations", "torque_residual", "kkt_error", "unmet_coordinates"],
        index=index,
    )
    rep.attrs["solve_seconds"] = seconds
    if frame_seconds is not None:
        rep["solve_seconds"] = frame_seconds  # each frame's C++ solve [s]
    bad = rep.index[rep["status"] != "optimal"]
    for df in (act, frc, rep):
        df.attrs.update(
            source=src, in_degrees=False, failed=bool(len(bad)), failed_frames=list(bad)
        )
    if len(bad):
        first = rep.loc[bad[0]]
        warnings.warn(
            f"static optimization failed at {len(bad)} of {len(rep)} frames (first t = "
            f"{bad[0]:.4f} s, {first['status']}); coordinates lacking strength: "
            f"{first['unmet_coordinates'] or 'none reported'}; results sealed as failed "
            "(attrs['failed'])",
            RuntimeWarning,
            stacklevel=2,
        )
    return act, frc, rep
