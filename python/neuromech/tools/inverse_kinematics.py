"""Inverse kinematics of a marker trial, with OpenSim's InverseKinematicsTool objective.

Per frame: minimize sum_i w_i |p_i(q) - x_i|^2 / W + sum_j w_j (q_j - qref_j)^2 over q (Simbody's
assembly goals as OpenSim weights them: W = sum of the weights of the markers present), where p_i
are model markers, x_i the measured ones (missing samples skipped) and qref the coordinate tasks'
targets (constant, or per frame from a coordinate file: OpenSim's value_type from_file); solved
in C++ by Levenberg-Marquardt, warm started from the previous frame.
"""

from __future__ import annotations

import os
import sys
import time as _time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import _core
from ..io import read_storage, read_trc, table_in_degrees
from ..models import load_model

__all__ = ["FROM_FILE", "IKTasks", "run_inverse_kinematics"]


#: The value of a coordinate task whose target comes, per frame, from the coordinate file.
FROM_FILE = "from_file"


@dataclass
class IKTasks:
    """Marker weights and coordinate tasks (OpenSim IKTaskSet)."""

    marker_weights: dict[str, float] = field(default_factory=dict)
    #: coordinate -> (weight, value): a number (manual_value, in degrees for rotational
    #: coordinates and meters otherwise, as OpenSim setups give it), None (the coordinate's
    #: default value) or :data:`FROM_FILE` (the coordinate's value at each frame's time in
    #: ``coordinate_file``)
    coordinate_tasks: dict[str, tuple[float, float | str | None]] = field(default_factory=dict)
    #: coordinates table (.mot/.sto) for the from_file tasks (OpenSim's <coordinate_file>)
    coordinate_file: Path | None = None

    @classmethod
    def from_setup(cls, path: str | os.PathLike) -> IKTasks:
        """Reads the IKTaskSet and <coordinate_file> of an OpenSim IK setup file (tasks with
        apply=false are dropped; manual values of rotational coordinates are in degrees there, as
        OpenSim reads them; a relative coordinate file is taken from the setup's folder, as
        OpenSim runs the tool there). Raises ValueError for a from_file task without a
        coordinate file and for an unknown value_type."""
        path = Path(path)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise ValueError(f"{path}: XML parse error: {e}") from e
        tasks = cls()
        tool = root if root.tag == "InverseKinematicsTool" else root.find("InverseKinematicsTool")
        cfile = (tool.findtext("coordinate_file") or "").strip() if tool is not None else ""
        if cfile and cfile.lower() != "unassigned":
            tasks.coordinate_file = (
                Path(cfile) if Path(cfile).is_absolute() else path.parent / cfile
            )
        for el in root.iter():
            if el.tag not in ("IKMarkerTask", "IKCoordinateTask"):
                continue
            name = el.get("name", "")
            apply = (el.findtext("apply") or "true").strip().lower() == "true"
            weight = float((el.findtext("weight") or "1").strip())
            if not apply:
                continue
            if el.tag == "IKMarkerTask":
                tasks.marker_weights[name] = weight
                continue
            vt = (el.findtext("value_type") or "default_value").strip()
            if vt == "from_file":
                if tasks.coordinate_file is None:
                    raise ValueError(
                        f"{path}: coordinate task '{name}' uses value_type from_file but the "
                        "setup has no <coordinate_file>"
                    )
                value: float | str | None = FROM_FILE
            elif vt == "manual_value":
                value = float((el.findtext("value") or "0").strip())
            elif vt == "default_value":
                value = None
            else:
                raise ValueError(
                    f"{path}: coordinate task '{name}': value_type '{vt}' is none of "
                    "default_value, manual_value, from_file"
                )
            tasks.coordinate_tasks[name] = (weight, value)
        return tasks


def _file_targets(
    model: _core.Model, path: Path | None, names: list[str], times: np.ndarray
) -> np.ndarray:
    """The from_file targets (len(times), len(names)) in model units, as OpenSim's IK builds
    them: the coordinate file's columns (rotational ones converted from degrees when the file
    is in degrees) through interpolating quintic GCV splines, evaluated at the frame times."""
    if path is None:
        raise ValueError(
            f"coordinate tasks {names} use from_file but IKTasks.coordinate_file is not set"
        )
    df = read_storage(path)
    deg = table_in_degrees(df)
    cols = {}
    for c in df.columns:
        key = str(c)
        if key.startswith("/") and key.endswith("/value"):
            key = key.split("/")[-2]
        cols.setdefault(key, c)
    missing = [n for n in names if n not in cols]
    if missing:
        raise ValueError(f"{path}: no column for the from_file coordinate tasks {missing}")
    t = np.asarray(df.index, dtype=float)
    if t.size < 6:
        raise ValueError(f"{path}: {t.size} frames; from_file targets need at least 6 (quintic)")
    lo, hi = float(times.min()), float(times.max())
    tol = 1e-9 * max(float(t[-1] - t[0]), 1.0)
    if lo < t[0] - tol or hi > t[-1] + tol:
        raise ValueError(f"{path}: covers {t[0]}..{t[-1]} s but the IK frames span {lo}..{hi} s")
    data = np.column_stack([df[cols[n]].to_numpy(dtype=float) for n in names])
    if not np.all(np.isfinite(data)):
        r, c = np.argwhere(~np.isfinite(data))[0]
        raise ValueError(f"{path}: coordinate '{names[c]}' is not finite at time {t[r]} s")
    rot = model.coordinate_is_rotational
    for j, n in enumerate(names):
        if deg and rot[model.coordinate_index(n)]:
            data[:, j] = np.deg2rad(data[:, j])
    spline = _core.SmoothingSpline(5, t, data, 0.0)
    return np.array([spline(float(x), 0) for x in times]).reshape(len(times), len(names))


def run_inverse_kinematics(
    model: _core.Model | str | os.PathLike,
    markers: pd.DataFrame | str | os.PathLike,
    tasks: IKTasks | None = None,
    *,
    time_range: tuple[float, float] | None = None,
    progress: bool = False,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Solves IK for each frame of a marker trial.

    Args:
        model: a Model or an .osim path (its markers are matched to the trial's by name).
        markers: :func:`neuromech.io.read_trc` output or a .trc path (meters).
        tasks: weights; default: every model marker found in the trial with weight 1.
            Coordinate tasks' targets are constants or, for :data:`FROM_FILE` tasks, the
            coordinate file's values at each frame's time (see :class:`IKTasks`).

    Returns:
        (coordinates, errors): coordinates in model units (radians, meters) indexed by time, and a
        per-frame report (rms and max marker error [m], worst marker, iterations, converged).

    Raises:
        ValueError: a task names a marker or coordinate the model lacks, no usable markers.
    """
    if not isinstance(model, _core.Model):
        model = load_model(model)
    df = read_trc(markers) if not isinstance(markers, pd.DataFrame) else markers
    src = df.attrs.get("source", "markers")
    trial_markers = list(dict.fromkeys(df.columns.get_level_values(0)))
    if tasks is None:
        tasks = IKTasks({m: 1.0 for m in model.marker_names if m in trial_markers})
    names, weights = [], []
    for name, w in tasks.marker_weights.items():
        if name not in model.marker_names:
            raise ValueError(f"IK task marker '{name}' is not a marker of model '{model.name}'")
        if name not in trial_markers:
            continue  # OpenSim skips tasks without data
        names.append(name)
        weights.append(w)
    if not names:
        raise ValueError(f"{src}: none of the model's markers is in the trial")
    coords, cweights, ctargets, from_file = [], [], [], []
    rot = model.coordinate_is_rotational
    for cname, (w, value) in tasks.coordinate_tasks.items():
        i = model.coordinate_index(cname)
        coords.append(i)
        cweights.append(w)
        if value is None:
            ctargets.append(model.default_q[i])
        elif isinstance(value, str):
            if value != FROM_FILE:
                raise ValueError(
                    f"coordinate task '{cname}': value '{value}' is no number, None or "
                    f"'{FROM_FILE}'"
                )
            from_file.append(len(ctargets))
            ctargets.append(np.nan)  # per frame, below
        else:
            ctargets.append(np.deg2rad(value) if rot[i] else value)
    # OpenSim's objective (Simbody Assembler goals Markers + QValue) is
    # sum_i w_i r_i^2 / (2 W) + sum_j w_j (q_j - qref_j)^2 / 2 with W the total weight of the
    # markers present in the frame; the C++ solver minimizes sum_i w_i r_i^2 + sum_j w_j' d_j^2,
    # the same minimum with w_j' = W w_j: one solver per set of present markers.
    marker_ix = [model.marker_index(n) for n in names]
    mw = np.asarray(weights, dtype=float)
    solvers: dict[bytes, _core.InverseKinematicsSolver] = {}

    def solver_for(present: np.ndarray) -> _core.InverseKinematicsSolver:
        key = present.tobytes() if coords else b""
        if key not in solvers:
            total = float(mw[present].sum()) if coords else 1.0
            scale = total if total > 0 else 1.0
            solvers[key] = _core.InverseKinematicsSolver(
                model, marker_ix, weights, coords, [scale * w for w in cweights]
            )
        return solvers[key]

    t = np.asarray(df.index, dtype=float)
    sel = np.ones(t.size, bool)
    if time_range is not None:
        sel = (t >= time_range[0] - 1e-12) & (t <= time_range[1] + 1e-12)
    X = np.stack([df[n].to_numpy(float) for n in names], axis=1)  # (frames, markers, 3)
    q = np.array(model.default_q, dtype=float)
    ct = np.array(ctargets, dtype=float)
    rows, reports = [], []
    frames = np.flatnonzero(sel)
    file_ct = None
    if from_file:
        file_ct = _file_targets(
            model,
            tasks.coordinate_file,
            [model.coordinate_names[coords[j]] for j in from_file],
            t[frames],
        )
    t0 = _time.perf_counter()
    for k, f in enumerate(frames):
        if file_ct is not None:
            ct[from_file] = file_ct[k]
        q, rep, _ = solver_for(np.isfinite(X[f]).all(axis=1)).solve(q, X[f], ct)
        rows.append(q.copy())
        reports.append(
            (
                rep.rms_marker_error,
                rep.max_marker_error,
                names[rep.max_error_marker] if rep.max_error_marker >= 0 else "",
                rep.markers_used,
                rep.iterations,
                rep.converged,
            )
        )
        if progress and (k % 25 == 0 or k == frames.size - 1):
            print(
                f"\rinverse kinematics: frame {k + 1}/{frames.size}",
                end="",
                file=sys.stderr,
                flush=True,
            )
    if progress:
        print(f" ({_time.perf_counter() - t0:.2f} s)", file=sys.stderr)
    idx = pd.Index(t[frames], name="time")
    out = pd.DataFrame(np.array(rows), columns=list(model.coordinate_names), index=idx)
    out.attrs.update(name="Coordinates", in_degrees=False, source=src)
    err = pd.DataFrame(
        reports,
        index=idx,
        columns=[
            "rms_error",
            "max_error",
            "worst_marker",
            "markers_used",
            "iterations",
            "converged",
        ],
    )
    return out, err
