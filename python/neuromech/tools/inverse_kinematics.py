"""Inverse kinematics of a marker trial, with OpenSim's InverseKinematicsTool objective.

Per frame: minimize sum_i w_i |p_i(q) - x_i|^2 + sum_j w_j (q_j - qref_j)^2 over q, where p_i are
model markers, x_i the measured ones (missing samples skipped) and qref the coordinate tasks'
targets; solved in C++ by Levenberg-Marquardt, warm started from the previous frame.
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
from ..io import read_trc
from ..models import load_model

__all__ = ["IKTasks", "run_inverse_kinematics"]


@dataclass
class IKTasks:
    """Marker weights and coordinate tasks (OpenSim IKTaskSet)."""

    marker_weights: dict[str, float] = field(default_factory=dict)
    #: coordinate -> (weight, value in model units or None for the coordinate's default value)
    coordinate_tasks: dict[str, tuple[float, float | None]] = field(default_factory=dict)

    @classmethod
    def from_setup(cls, path: str | os.PathLike) -> IKTasks:
        """Reads the IKTaskSet of an OpenSim IK setup file (tasks with apply=false are dropped;
        manual values of rotational coordinates are in degrees there, as OpenSim reads them)."""
        path = Path(path)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise ValueError(f"{path}: XML parse error: {e}") from e
        tasks = cls()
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
            else:
                vt = (el.findtext("value_type") or "default_value").strip()
                if vt == "from_file":
                    raise ValueError(
                        f"{path}: coordinate task '{name}' uses value_type from_file, "
                        "which is not supported yet"
                    )
                value = (
                    float((el.findtext("value") or "0").strip()) if vt == "manual_value" else None
                )
                tasks.coordinate_tasks[name] = (weight, value)
        return tasks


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
    coords, cweights, ctargets = [], [], []
    rot = model.coordinate_is_rotational
    for cname, (w, value) in tasks.coordinate_tasks.items():
        i = model.coordinate_index(cname)
        coords.append(i)
        cweights.append(w)
        if value is None:
            ctargets.append(model.default_q[i])
        else:
            ctargets.append(np.deg2rad(value) if rot[i] else value)
    solver = _core.InverseKinematicsSolver(
        model, [model.marker_index(n) for n in names], weights, coords, cweights
    )
    t = np.asarray(df.index, dtype=float)
    sel = np.ones(t.size, bool)
    if time_range is not None:
        sel = (t >= time_range[0] - 1e-12) & (t <= time_range[1] + 1e-12)
    X = np.stack([df[n].to_numpy(float) for n in names], axis=1)  # (frames, markers, 3)
    q = np.array(model.default_q, dtype=float)
    ct = np.array(ctargets, dtype=float)
    rows, reports = [], []
    frames = np.flatnonzero(sel)
    t0 = _time.perf_counter()
    for k, f in enumerate(frames):
        q, rep, _ = solver.solve(q, X[f], ct)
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
