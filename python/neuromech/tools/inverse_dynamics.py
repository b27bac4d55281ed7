"""Inverse dynamics of a whole trial, as OpenSim's InverseDynamicsTool computes it.

Pipeline (OpenSim 4.x semantics, so the numbers agree):
1. coordinates from a ``.mot``/``.sto`` (degrees converted to radians for rotational coordinates);
2. optional low-pass filtering: the signal is padded by half its length with odd reflection
   (``Signal::Pad``) and filtered forward and backward with a 3rd-order Butterworth IIR
   (``Signal::LowpassIIR``), resampled first if the sampling is not uniform;
3. quintic GCV splines (Woltring 1986, zero error variance: interpolating) give q, qdot and qddot;
4. at each frame in the time range, tau = M qdd + b + g - J^T F_ext with the external loads of an
   ExternalLoads ``.xml`` (natural cubic splines through the load data).
Output: a DataFrame indexed by time with ``<coordinate>_moment`` / ``<coordinate>_force`` columns.
"""

from __future__ import annotations

import os
import sys
import time as _time
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import _core
from ..io import coordinate_columns, read_storage, table_in_degrees
from ..models import load_model

__all__ = [
    "InverseDynamicsSetup",
    "coordinate_splines",
    "lowpass_iir",
    "pad_signal",
    "run_inverse_dynamics",
]

MUSCLE_TYPES = {
    "Thelen2003Muscle",
    "Millard2012EquilibriumMuscle",
    "Millard2012AccelerationMuscle",
    "DeGrooteFregly2016Muscle",
    "RigidTendonMuscle",
    "Schutte1993Muscle_Deprecated",
    "Delp1990Muscle_Deprecated",
    "McKibbenActuator",
}


def pad_signal(x: np.ndarray, pad: int) -> np.ndarray:
    """Pads a 1-D signal by ``pad`` samples at each end with odd reflection (OpenSim Signal::Pad)."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if pad <= 0:
        return x.copy()
    if pad > n - 1:
        raise ValueError(f"pad_signal: pad {pad} needs more than {pad} samples, got {n}")
    head = 2.0 * x[0] - x[pad:0:-1]
    tail = 2.0 * x[-1] - x[n - 2 : n - 2 - pad : -1]
    return np.concatenate([head, x, tail])


def lowpass_iir(x: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Zero-lag 3rd-order Butterworth low-pass, forward then backward (OpenSim Signal::LowpassIIR).

    The first four samples of each pass are copied through, as OpenSim does.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if dt <= 0 or n < 4:
        raise ValueError(f"lowpass_iir: need dt > 0 and >= 4 samples (dt={dt}, n={n})")
    fs = 1.0 / dt
    fc = cutoff_hz if cutoff_hz < 0.5 * fs else 0.49 * fs
    wa = np.tan(2.0 * np.pi * fc * dt / 2.0)
    wa2, wa3 = wa * wa, wa**3
    den = (wa + 1.0) * (wa2 + wa + 1.0)
    a = np.array([wa3, 3 * wa3, 3 * wa3, wa3]) / den
    b1 = (3 * wa3 + 2 * wa2 - 2 * wa - 3) / den
    b2 = (3 * wa3 - 2 * wa2 - 2 * wa + 3) / den
    b3 = (wa - 1.0) * (wa2 - wa + 1.0) / den

    def one_pass(s: np.ndarray) -> np.ndarray:
        f = np.empty_like(s)
        f[:4] = s[:4]
        for i in range(3, n):
            f[i] = (
                a[0] * s[i]
                + a[1] * s[i - 1]
                + a[2] * s[i - 2]
                + a[3] * s[i - 3]
                - b1 * f[i - 1]
                - b2 * f[i - 2]
                - b3 * f[i - 3]
            )
        return f

    return one_pass(one_pass(x)[::-1])[::-1]


@dataclass
class InverseDynamicsSetup:
    """What an OpenSim ``<InverseDynamicsTool>`` setup file says (paths resolved)."""

    model_file: Path | None
    coordinates_file: Path
    external_loads_file: Path | None = None
    lowpass_cutoff_hz: float = -1.0
    time_range: tuple[float, float] = (-np.inf, np.inf)
    forces_to_exclude: list[str] = field(default_factory=lambda: ["Muscles"])
    output_file: str = "inverse_dynamics.sto"

    @classmethod
    def from_xml(cls, path: str | os.PathLike) -> InverseDynamicsSetup:
        """Reads an OpenSim ID setup; relative paths are taken from the setup file's folder."""
        path = Path(path)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise ValueError(f"{path}: XML parse error: {e}") from e
        tool = root if root.tag == "InverseDynamicsTool" else root.find("InverseDynamicsTool")
        if tool is None:
            raise ValueError(f"{path}: no <InverseDynamicsTool> element")

        def text(tag: str) -> str:
            el = tool.find(tag)
            return (el.text or "").strip() if el is not None else ""

        def resolve(p: str) -> Path | None:
            if not p or p.lower() == "unassigned":
                return None
            q = Path(p)
            return q if q.is_absolute() else (path.parent / q)

        coords = resolve(text("coordinates_file"))
        if coords is None:
            raise ValueError(f"{path}: <coordinates_file> is empty")
        tr = text("time_range").split()
        return cls(
            model_file=resolve(text("model_file")),
            coordinates_file=coords,
            external_loads_file=resolve(text("external_loads_file")),
            lowpass_cutoff_hz=float(text("lowpass_cutoff_frequency_for_coordinates") or -1),
            time_range=(float(tr[0]), float(tr[1])) if len(tr) == 2 else (-np.inf, np.inf),
            forces_to_exclude=text("forces_to_exclude").split() or ["Muscles"],
            output_file=text("output_gen_force_file") or "inverse_dynamics.sto",
        )


def _uniform(t: np.ndarray) -> tuple[bool, float]:
    dt = np.diff(t)
    dtmin = float(dt.min())
    avg = (t[-1] - t[0]) / (t.size - 1)
    return (avg - dtmin) <= np.finfo(float).eps, dtmin


COORDINATE_FORCE_TYPES = (
    "CoordinateLimitForce",
    "SpringGeneralizedForce",
    "ExpressionBasedCoordinateForce",
)


def _check_forces(model: _core.Model, exclude: Sequence[str]) -> list[str]:
    # neuromech applies gravity, external loads and the passive coordinate forces; other forces
    # must be excluded. Returns the passive coordinate forces to exclude (by name).
    excluded_all_muscles = "Muscles" in exclude or "Actuators" in exclude
    applied = set(model.coordinate_force_names)
    excluded_passive = []
    for f in model.spec.forces:
        if f.type in COORDINATE_FORCE_TYPES:
            if f.name in applied and (f.name in exclude or f.type in exclude or "All" in exclude):
                excluded_passive.append(f.name)
            continue
        if f.name in exclude or f.type in exclude:
            continue
        if excluded_all_muscles and f.type in MUSCLE_TYPES:
            continue
        if f.type in ("SmoothSphereHalfSpaceForce", "HuntCrossleyForce") or f.type.endswith(
            "Actuator"
        ):
            if "Actuators" in exclude or "All" in exclude:
                continue
        if "All" in exclude:
            continue
        raise ValueError(
            f"{model.spec.source_file}:{f.line}: force <{f.type}> '{f.name}' is not excluded and "
            "neuromech's inverse dynamics does not model it yet; add it to forces_to_exclude"
        )
    return excluded_passive


def coordinate_splines(
    model: _core.Model,
    coordinates: pd.DataFrame | str | os.PathLike,
    *,
    lowpass_hz: float | None = None,
    time_range: tuple[float, float] | None = None,
    in_degrees: bool | None = None,
    return_knots: bool = False,
) -> tuple[_core.SmoothingSpline, np.ndarray, np.ndarray, str]:
    """Coordinates of a trial as OpenSim's tools prepare them: (quintic splines of the columns in
    radians/meters, their q indices, the frame times in ``time_range``, the source name), plus
    the spline knots (the processed time axis, padding included when filtering) when
    ``return_knots``.
    Filtering: OpenSim's pad + 3rd-order Butterworth (see the module docstring).
    ``time_range=None``: the file's own frame times (the splines span them). A given range follows
    OpenSim's tools: frames of the processed axis from the last one at or before its start to
    the last one at or before its end, so with filtering a range reaching beyond the file
    (e.g. an OpenSim setup's default, infinite, range) includes padded frames, as OpenSim's do."""
    df = read_storage(coordinates) if not isinstance(coordinates, pd.DataFrame) else coordinates
    src = df.attrs.get("source", "coordinates")
    deg = table_in_degrees(df, in_degrees)
    names = list(model.coordinate_names)
    cols = {key: df[c].to_numpy(dtype=float) for c, key in coordinate_columns(df, model).items()}
    t = np.asarray(df.index, dtype=float)
    if t.size < 6:
        raise ValueError(
            f"{src}: {t.size} frames; inverse dynamics needs at least 6 (quintic splines)"
        )
    data = np.column_stack([cols[n] for n in cols]) if cols else np.zeros((t.size, 0))
    if not np.all(np.isfinite(data)):
        r, c = np.argwhere(~np.isfinite(data))[0]
        raise ValueError(f"{src}: coordinate '{list(cols)[c]}' is not finite at time {t[r]} s")
    ts = t
    if lowpass_hz is not None and lowpass_hz >= 0:
        # As Storage::pad then Storage::lowpassIIR: pad time and data by half the length, resample
        # at the smallest interval when the padded sampling is not uniform, then filter.
        pad = ts.size // 2
        ts = pad_signal(ts, pad)
        data = np.column_stack([pad_signal(data[:, j], pad) for j in range(data.shape[1])])
        uniform, dtmin = _uniform(ts)
        if not uniform:
            sp = _core.SmoothingSpline(5, ts, data, 0.0)
            grid = []
            x = float(ts[0])
            while x <= ts[-1]:  # GCVSplineSet::constructStorage accumulates x += dt
                grid.append(x)
                x += dtmin
            ts = np.array(grid)
            data = np.array([sp(x, 0) for x in ts])
        data = np.column_stack(
            [lowpass_iir(data[:, j], dtmin, lowpass_hz) for j in range(data.shape[1])]
        )
    rot = dict(zip(names, model.coordinate_is_rotational))
    if deg:
        for j, n in enumerate(cols):
            if rot[n]:
                data[:, j] = np.deg2rad(data[:, j])
    spline = _core.SmoothingSpline(5, ts, data, 0.0)
    idx = np.array([model.coordinate_index(n) for n in cols], dtype=int)
    if time_range is None:
        # The file's own frames, never the padding added for the filter (nor, when the padded
        # axis was resampled, grid times shifted off the file's first and last time).
        frames = t.copy()
    else:
        # OpenSim's findIndex (last frame at or before a time) on the processed time axis; with
        # filtering that axis includes the padding, so padded frames inside the range count too
        # (as InverseDynamicsTool and AnalyzeTool with that range report them).
        lo, hi = time_range
        start_t, final_t = max(ts[0], lo), min(ts[-1], hi)
        i0 = max(int(np.searchsorted(ts, start_t, side="right")) - 1, 0)
        i1 = max(int(np.searchsorted(ts, final_t, side="right")) - 1, 0)
        frames = ts[i0 : i1 + 1]
    if return_knots:
        return spline, idx, frames, src, ts
    return spline, idx, frames, src


def run_inverse_dynamics(
    model: _core.Model | str | os.PathLike,
    coordinates: pd.DataFrame | str | os.PathLike,
    *,
    external_loads: str | os.PathLike | None = None,
    lowpass_hz: float | None = None,
    time_range: tuple[float, float] | None = None,
    forces_to_exclude: Sequence[str] = ("Muscles",),
    in_degrees: bool | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Generalized forces of a trial [N m or N], one row per coordinate frame in ``time_range``.

    Args:
        model: a Model or an .osim path.
        coordinates: a DataFrame from :func:`neuromech.io.read_storage` or a .mot/.sto path;
            columns are coordinate names (missing coordinates stay at their default value).
        external_loads: an OpenSim ExternalLoads .xml whose <datafile> holds the loads.
        lowpass_hz: cutoff of OpenSim's coordinate filter; None or negative: no filtering.
        time_range: (start, end) [s] as OpenSim's tools select frames; None: the file's frames
            (see :func:`coordinate_splines`).
        forces_to_exclude: as OpenSim's: force names, types, ``"Muscles"``, ``"Actuators"`` or
            ``"All"``. Gravity, the external loads and the model's passive coordinate forces
            (CoordinateLimitForce, SpringGeneralizedForce, ExpressionBasedCoordinateForce) are
            applied unless excluded, as in OpenSim; every other force element (muscles,
            actuators, contact) must be excluded.
        in_degrees: overrides the file's inDegrees header.

    Raises:
        ValueError: a column names no coordinate, angles' units unknown, non-finite values, a
            force element that would be ignored silently, too few frames.
    """
    if not isinstance(model, _core.Model):
        model = load_model(model)
    excluded_passive = _check_forces(model, list(forces_to_exclude))
    spline, idx, frames, src = coordinate_splines(
        model, coordinates, lowpass_hz=lowpass_hz, time_range=time_range, in_degrees=in_degrees
    )
    loads = None
    if external_loads is not None:
        spec = _core.read_external_loads(os.fspath(external_loads))
        if not spec.resolved_data_file:
            raise ValueError(f"{external_loads}: <datafile> is empty")
        loads = _core.ExternalLoads(model, spec, _core.read_storage(spec.resolved_data_file))
    out = np.zeros((frames.size, model.nu))
    q = np.array(model.default_q, dtype=float)
    u = np.zeros(model.nu)
    qdd = np.zeros(model.nu)
    t0 = _time.perf_counter()
    for k, tk in enumerate(frames):
        q[idx], u[idx], qdd[idx] = spline(tk, 0), spline(tk, 1), spline(tk, 2)
        bf = loads.body_forces(model, q, tk) if loads is not None else None
        out[k] = model.inverse_dynamics(q, u, qdd, bf)
        if excluded_passive:  # inverse dynamics subtracted them: add back the excluded ones
            out[k] += model.coordinate_forces(q, u, excluded_passive)
        if progress and (k % 50 == 0 or k == frames.size - 1):
            print(
                f"\rinverse dynamics: frame {k + 1}/{frames.size}",
                end="",
                file=sys.stderr,
                flush=True,
            )
    if progress:
        print(f" ({_time.perf_counter() - t0:.2f} s)", file=sys.stderr)
    names = list(model.coordinate_names)
    labels = [
        f"{n}_{'moment' if r else 'force'}" for n, r in zip(names, model.coordinate_is_rotational)
    ]
    res = pd.DataFrame(out, columns=labels, index=pd.Index(frames, name="time"))
    res.attrs.update(name="Inverse Dynamics Generalized Forces", in_degrees=False, source=src)
    return res
