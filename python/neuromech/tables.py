"""RMS tables of the validation (Mansouri et al. 2017, Tables I and II) as DataFrames, Markdown, CSV, LaTeX.

- Table I (:func:`joint_angle_rms_table`): one row per coordinate, one column per comparison
  (default ``simulated-to-synthetic`` and ``simulated-to-noisy``), RMS over time of the joint-angle
  difference in **degrees**.
- Table II (:func:`position_rms_table`): one row per task position (default CoM, torso, left
  calcaneus), one column per comparison, RMS over time of the 3-D Euclidean distance in **meters**
  (``per_axis=True`` adds x/y/z columns under each comparison).

Compared series must share the simulated time samples (within 1e-9 s) or cover them, in which case
they are linearly interpolated onto them (``interpolate=True``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "DEFAULT_TASKS",
    "joint_angle_rms_table",
    "position_rms_table",
    "rms",
    "task_positions",
    "to_latex",
    "to_markdown",
    "write_table",
]

#: Table II's task positions: name -> (body, station in body frame [m]; None = body mass centre);
#: ``None`` for the whole-body centre of mass.
DEFAULT_TASKS: dict[str, tuple[str, object] | None] = {
    "CoM": None,
    "torso": ("torso", None),
    "left calcaneus": ("calcn_l", None),
}


def rms(x, axis: int = 0) -> np.ndarray:
    """Root mean square along ``axis`` (NaN-free input required)."""
    a = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(a * a, axis=axis))


def _align(ref: pd.DataFrame, other: pd.DataFrame, what: str, interpolate: bool) -> pd.DataFrame:
    t = np.asarray(ref.index, dtype=float)
    to = np.asarray(other.index, dtype=float)
    if to.shape == t.shape and np.allclose(to, t, rtol=0, atol=1e-9):
        return other
    if not interpolate:
        raise ValueError(
            f"{what}: time samples differ from the simulation's (pass interpolate=True)"
        )
    if t[0] < to[0] - 1e-9 or t[-1] > to[-1] + 1e-9:
        raise ValueError(
            f"{what}: covers {to[0]}-{to[-1]} s, the simulation {t[0]}-{t[-1]} s; cannot interpolate"
        )
    data = {c: np.interp(t, to, other[c].to_numpy(float)) for c in other.columns}
    return pd.DataFrame(data, index=ref.index)


def _finite(a: np.ndarray, what: str) -> None:
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: {int((~np.isfinite(a)).sum())} non-finite values")


def joint_angle_rms_table(
    simulated: pd.DataFrame,
    comparisons: Mapping[str, pd.DataFrame],
    *,
    coordinates: Sequence[str] | None = None,
    in_degrees: bool = False,
    labels: Mapping[str, str] | None = None,
    interpolate: bool = False,
) -> pd.DataFrame:
    """Table I: RMS [deg] of ``comparisons[k] - simulated`` per coordinate (rows) and comparison.

    Inputs are time x coordinate tables in radians (model units; ``in_degrees=True`` if they are
    degrees). ``coordinates`` defaults to the simulated columns; pass the rotational ones (e.g.
    ``[n for n, r in zip(model.coordinate_names, model.coordinate_is_rotational) if r]``).
    ``labels`` renames rows (e.g. ``{"hip_flexion_r": "Hip flexion (R)"}``).
    """
    coords = list(coordinates if coordinates is not None else simulated.columns)
    missing = [c for c in coords if c not in simulated.columns]
    if missing:
        raise ValueError(f"joint_angle_rms_table: simulated lacks coordinates {missing}")
    ref = simulated[coords].astype(float)
    _finite(ref.to_numpy(), "simulated")
    scale = 1.0 if in_degrees else 180.0 / np.pi
    out = {}
    for name, df in comparisons.items():
        miss = [c for c in coords if c not in df.columns]
        if miss:
            raise ValueError(f"joint_angle_rms_table: '{name}' lacks coordinates {miss}")
        other = _align(ref, df[coords].astype(float), name, interpolate)
        d = other.to_numpy() - ref.to_numpy()
        _finite(d, name)
        out[name] = scale * rms(d)
    table = pd.DataFrame(out, index=pd.Index(coords, name="coordinate"))
    if labels:
        table = table.rename(index=dict(labels))
    table.attrs["units"] = "deg"
    return table


def _xyz(df: pd.DataFrame, what: str) -> np.ndarray:
    cols = [c for c in ("x", "y", "z") if c in df.columns]
    if len(cols) != 3:
        raise ValueError(f"{what}: needs columns x, y, z, has {list(df.columns)}")
    a = df[cols].to_numpy(float)
    _finite(a, what)
    return a


def position_rms_table(
    simulated: Mapping[str, pd.DataFrame],
    comparisons: Mapping[str, Mapping[str, pd.DataFrame]],
    *,
    per_axis: bool = False,
    interpolate: bool = False,
) -> pd.DataFrame:
    """Table II: RMS [m] of the 3-D distance between compared and simulated task positions.

    ``simulated[task]``: time x (x, y, z) [m] (see :func:`task_positions`); ``comparisons[label][task]``
    the same for each comparison. Rows: tasks; columns: comparisons (with ``per_axis``, a
    (comparison, component) MultiIndex with components ``3-D``, ``x``, ``y``, ``z``).
    """
    tasks = list(simulated)
    rows = []
    for task in tasks:
        ref = simulated[task]
        a = _xyz(ref, f"simulated '{task}'")
        row = {}
        for label, comp in comparisons.items():
            if task not in comp:
                raise ValueError(f"position_rms_table: comparison '{label}' lacks task '{task}'")
            b = _xyz(_align(ref, comp[task], f"{label} '{task}'", interpolate), f"{label} '{task}'")
            d = b - a
            row[(label, "3-D")] = float(np.sqrt(np.mean(np.sum(d * d, axis=1))))
            if per_axis:
                for k, ax in enumerate("xyz"):
                    row[(label, ax)] = float(rms(d[:, k]))
        rows.append(row)
    table = pd.DataFrame(rows, index=pd.Index(tasks, name="task"))
    table.columns = pd.MultiIndex.from_tuples(table.columns, names=["comparison", "component"])
    if not per_axis:
        table.columns = table.columns.droplevel(1)
    table.attrs["units"] = "m"
    return table


def task_positions(
    model, q: pd.DataFrame, tasks: Mapping[str, tuple[str, object] | None] | None = None
) -> dict[str, pd.DataFrame]:
    """Ground-frame positions [m] of task points along ``q`` (time x coordinates, model units):
    the whole-body CoM (``None``) or a body station (``(body, station)``, station None = the body's
    mass centre). Returns task -> DataFrame(x, y, z) indexed like ``q``."""
    tasks = DEFAULT_TASKS if tasks is None else tasks
    names = list(model.coordinate_names)
    missing = [n for n in names if n not in q.columns]
    if missing:
        raise ValueError(f"task_positions: q lacks coordinates {missing}")
    Q = q[names].to_numpy(float)
    out = {}
    for task, spec in tasks.items():
        if spec is None:
            P = np.stack([np.asarray(model.center_of_mass(row)).ravel() for row in Q])
        else:
            body, station = spec
            s = np.asarray(
                model.body_mass_center(body) if station is None else station, dtype=float
            )
            P = np.stack([np.asarray(model.station_position(row, body, s)).ravel() for row in Q])
        out[task] = pd.DataFrame(P, index=q.index, columns=["x", "y", "z"])
    return out


def _fmt(v, floatfmt: str) -> str:
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else format(float(v), floatfmt)
    return str(v)


def _flat_columns(df: pd.DataFrame) -> list[str]:
    if isinstance(df.columns, pd.MultiIndex):
        return [" ".join(str(p) for p in c) for c in df.columns]
    return [str(c) for c in df.columns]


def _md(s: str) -> str:
    """A Markdown table cell: pipes escaped, newlines as spaces."""
    return s.replace("|", "\\|").replace("\n", " ")


def to_markdown(df: pd.DataFrame, floatfmt: str = ".3g") -> str:
    """GitHub-flavoured Markdown table (index as the first column; no extra dependency). Pipes in
    the index, header and text cells are escaped."""
    head = [_md(str(df.index.name or ""))] + [_md(c) for c in _flat_columns(df)]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] + ["---:"] * df.shape[1]) + "|"]
    for idx, row in df.iterrows():
        cells = [_md(str(idx))] + [_md(_fmt(v, floatfmt)) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _tex(s: str) -> str:
    """Escapes LaTeX's special characters (a newline becomes a space)."""
    out = []
    for ch in s.replace("\n", " "):
        if ch == "\\":
            out.append(r"\textbackslash{}")
        elif ch in "_%&#${}":
            out.append("\\" + ch)
        elif ch == "~":
            out.append(r"\textasciitilde{}")
        elif ch == "^":
            out.append(r"\textasciicircum{}")
        else:
            out.append(ch)
    return "".join(out)


def to_latex(df: pd.DataFrame, caption: str = "", label: str = "", floatfmt: str = ".3g") -> str:
    """A ``table`` environment with a booktabs ``tabular`` (no extra dependency)."""
    head = [_tex(str(df.index.name or ""))] + [_tex(c) for c in _flat_columns(df)]
    body = [
        " & ".join([_tex(str(idx))] + [_tex(_fmt(v, floatfmt)) for v in row]) + r" \\"
        for idx, row in df.iterrows()
    ]
    units = df.attrs.get("units")
    cap = caption + (f" ({units})" if units and caption else "")
    out = [r"\begin{table}[t]", r"\centering"]
    if cap:
        out.append(rf"\caption{{{_tex(cap)}}}")
    if label:
        out.append(rf"\label{{{label}}}")
    out += [
        r"\begin{tabular}{l" + "r" * df.shape[1] + "}",
        r"\toprule",
        " & ".join(head) + r" \\",
        r"\midrule",
        *body,
        r"\bottomrule",
        r"\end{tabular}",
        r"\end{table}",
    ]
    return "\n".join(out) + "\n"


def write_table(
    df: pd.DataFrame,
    stem: str | os.PathLike,
    *,
    formats: Sequence[str] = ("md", "csv", "tex"),
    caption: str = "",
    floatfmt: str = ".3g",
) -> list[Path]:
    """Writes ``stem.md``, ``stem.csv`` (full precision) and ``stem.tex``; returns the paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for f in formats:
        p = stem.with_suffix("." + f)
        if f == "md":
            p.write_text(to_markdown(df, floatfmt), encoding="utf-8")
        elif f == "csv":
            df.to_csv(p, float_format="%.17g")
        elif f == "tex":
            p.write_text(
                to_latex(df, caption, label=f"tab:{stem.name}", floatfmt=floatfmt), encoding="utf-8"
            )
        else:
            raise ValueError(f"unknown table format '{f}' (md, csv, tex)")
        paths.append(p)
    return paths
