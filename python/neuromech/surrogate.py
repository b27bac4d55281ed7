"""Quadratic response surfaces of task positions over the CoM ground projection (Mansouri et al. 2017, eq. 1).

Each output (e.g. swing-foot x/y/z, torso x/y/z, in meters) is modelled as

    y = b0 + b1 X + b2 Y + b3 X^2 + b4 X Y + b5 Y^2

where (X, Y) is the projection of the whole-body centre of mass on the support plane (OpenSim's
ground x and z, since y is up). The coefficients are fitted by linear least squares to the samples
of one trial. The fit is computed on centred and scaled inputs (for conditioning: the CoM moves a
few centimetres around a mean far from the origin) and converted exactly back to the raw basis of
eq. 1, which is what :meth:`Surrogate.evaluate` and the JSON file hold.

An input that hardly moves in the trial carries no information about the surfaces' slope or
curvature along it; a quadratic fitted over a millimetre extrapolates to metres a few millimetres
away (seen: the lateral CoM of an anterior-posterior perturbation spans 1-3 mm and gave |b5| ~ 7e4
1/m, which made the closed loop fall). So the terms of an input whose sample span is below
``min_span`` (default 5 mm) are not fitted: their coefficients are zero, the surface is constant
along that input, and :attr:`Surrogate.dropped_terms` names them. When neither input spans
``min_span`` (a trial too short for the CoM to move), only b0 is fitted: each output is its mean.

A response surface is only supported by data over the region its samples cover (Myers, Montgomery
& Anderson-Cook 2016, "Response Surface Methodology", ch. 6). A perturbation along one direction
moves the CoM projection along a near-line (seen at 12 cm posterior: X-Y correlation -0.97), over
which a fit can be good while it extrapolates wildly a few millimetres off it (seen: 4 mm across it
asked the torso 5 cm forward). :attr:`Surrogate.domain` keeps the samples' path
(:class:`SurrogateDomain`), so that a user of the surfaces can measure how far from the data they
were evaluated (the balance experiment reports it for its closed loops).

``fit_surrogate(axes="principal")`` applies the ``min_span`` rule along the samples' principal
axes instead of along X and Y: U along their largest spread and V across it (the eigenvectors
of the inputs' covariance). A near-line path then gives surfaces that are constant across it
(quadratic in U alone) rather than fitted over its width. That is still eq. 1: a quadratic in
(U, V) is a quadratic in (X, Y), and when no term is dropped the fit equals the default one.
Measured on a 12 cm posterior reference trial (major span 10.7 cm, minor 5.4 mm): with
``min_span=0.01`` the closed loop's swing-foot and torso references stayed within the trial's
range, where the default fit asked the swing foot 12 cm across, 4 mm off the path.

``fit_surrogate(linear_outputs=...)`` fits the named outputs by eq. 1's linear terms only (b3 =
b4 = b5 = 0; the ``min_span`` rule still applies to b1 and b2). A quadratic reads whatever an
output did while the CoM passed along its path as curvature: the reference trials' lateral sway
of the torso and swing foot (a hump of 5 cm while the CoM moves 10 cm forward and back across
the foot at 12 cm) became surfaces that asked for that sway again wherever the closed loop's CoM
went, and bent away from the data off the path. Measured (12 cm, muscle-driven, trial seeds 0-2,
4 trials): fitted linear, the lateral rows took the anterior closed loop's swing foot from 82 to
32 mm RMS of the trial mean and its torso from 28 to 17 mm (the experiment's fit beyond 6 cm,
:data:`neuromech.experiment.LARGE_TRANSLATION_SURROGATE_FIT`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

__all__ = [
    "AXES",
    "PRINCIPAL_TERMS",
    "TERMS",
    "Surrogate",
    "SurrogateDomain",
    "design_matrix",
    "fit_surrogate",
    "load_surrogate",
    "trial_table",
]

#: Names of the six terms of eq. 1, in coefficient order.
TERMS = ("1", "X", "Y", "X^2", "XY", "Y^2")
#: The same in the principal coordinates of ``fit_surrogate(axes="principal")``.
PRINCIPAL_TERMS = ("1", "U", "V", "U^2", "UV", "V^2")

#: Default column names: CoM ground projection inputs and the swing-foot / torso outputs.
DEFAULT_INPUTS = ("com_x", "com_z")
DEFAULT_OUTPUTS = tuple(f"{task}_{a}" for task in ("swing_foot", "torso") for a in "xyz")

_FORMAT = "neuromech.surrogate"


def design_matrix(X, Y) -> np.ndarray:
    """The (n, 6) matrix [1, X, Y, X^2, XY, Y^2] of eq. 1 for 1-D arrays X, Y."""
    X = np.asarray(X, dtype=float).ravel()
    Y = np.asarray(Y, dtype=float).ravel()
    return np.column_stack([np.ones_like(X), X, Y, X * X, X * Y, Y * Y])


@dataclass
class SurrogateDomain:
    """Where a surrogate's samples lie: the polyline ``path`` ((n, 2), the fitted samples' inputs
    (X, Y) [m] in time order, thinned to about one point per ``step`` of path length)."""

    path: np.ndarray

    def __post_init__(self) -> None:
        self.path = np.asarray(self.path, dtype=float)
        if self.path.ndim != 2 or self.path.shape[1] != 2 or len(self.path) == 0:
            raise ValueError(f"SurrogateDomain: path must be (n >= 1, 2), got {self.path.shape}")
        if not np.isfinite(self.path).all():
            raise ValueError("SurrogateDomain: path is not finite")

    @classmethod
    def of_samples(cls, X, Y, step: float = 0.001) -> SurrogateDomain:
        """The samples (X, Y) [m] in their order, keeping a sample when it lies at least ``step``
        [m] > 0 from the last one kept (the first and last always are), so that every sample is
        within ``step`` of a kept point. ValueError for no samples or a bad step."""
        P = np.column_stack(
            [np.asarray(X, dtype=float).ravel(), np.asarray(Y, dtype=float).ravel()]
        )
        if len(P) == 0:
            raise ValueError("SurrogateDomain.of_samples: no samples")
        if not (step > 0 and np.isfinite(step)):
            raise ValueError(
                f"SurrogateDomain.of_samples: step must be finite and > 0 m, got {step}"
            )
        keep = [0]
        for k in range(1, len(P)):
            if np.hypot(*(P[k] - P[keep[-1]])) >= step:
                keep.append(k)
        if keep[-1] != len(P) - 1:
            keep.append(len(P) - 1)
        return cls(P[keep])

    def distance(self, X, Y) -> np.ndarray:
        """Distance [m] of the points (X, Y) [m] (broadcast together) to the path: to its
        nearest segment (or to its one point)."""
        X, Y = np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float))
        pts = np.stack([X.ravel(), Y.ravel()], axis=-1)
        a = self.path[:-1] if len(self.path) > 1 else self.path
        e = np.diff(self.path, axis=0) if len(self.path) > 1 else np.zeros((1, 2))
        len2 = (e * e).sum(axis=-1)
        out = np.empty(len(pts))
        # Points against all (m, 2) segments, in chunks of about 2e6 point-segment pairs.
        chunk = max(1, 2_000_000 // len(a))
        for k in range(0, len(pts), chunk):
            p = pts[k : k + chunk, None, :]
            with np.errstate(divide="ignore", invalid="ignore"):
                f = np.where(len2 > 0, ((p - a) * e).sum(axis=-1) / len2, 0.0)
            x = a + np.clip(f, 0.0, 1.0)[..., None] * e
            out[k : k + chunk] = np.sqrt(((p - x) ** 2).sum(axis=-1).min(axis=-1))
        return out.reshape(X.shape)

    def to_dict(self) -> dict:
        """JSON-ready: the path's rows."""
        return {"path": [[float(v) for v in row] for row in self.path]}

    @classmethod
    def from_dict(cls, d: dict, source: str = "surrogate") -> SurrogateDomain:
        """Inverse of :meth:`to_dict`; ValueError naming the missing or malformed entry."""
        if "path" not in d:
            raise ValueError(f"{source}: the surrogate domain lacks entry 'path'")
        try:
            return cls(np.array(d["path"], dtype=float))
        except ValueError as err:
            raise ValueError(f"{source}: {err}") from None


@dataclass
class Surrogate:
    """Fitted quadratic surfaces: ``coefficients[i]`` = (b0..b5) of ``outputs[i]`` in eq. 1.

    ``r2`` and ``rms`` (residual root mean square, output units) per output; ``n_samples`` used in
    the fit; ``condition`` the condition number of the (scaled) design matrix; ``x_range`` /
    ``y_range`` the span of the fitted inputs (surfaces extrapolate outside it);
    ``dropped_terms`` the terms of eq. 1 not fitted (coefficient 0) because their input spanned
    less than ``min_span`` (see the module docstring); ``domain`` the path of the fitted inputs
    (:class:`SurrogateDomain`; None for a surrogate saved without one); ``axes`` the coordinates
    the fit's terms were chosen in: ``"inputs"`` (X, Y) or ``"principal"`` (U along the samples'
    largest spread, V across; ``dropped_terms`` then names terms of U and V, e.g. ``"V^2"``);
    ``linear_outputs`` the outputs fitted by the linear terms only (their b3 = b4 = b5 = 0).
    """

    inputs: tuple[str, str]
    outputs: tuple[str, ...]
    coefficients: np.ndarray
    r2: np.ndarray
    rms: np.ndarray
    n_samples: int
    condition: float
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    metadata: dict = field(default_factory=dict)
    dropped_terms: tuple[str, ...] = ()
    domain: SurrogateDomain | None = None
    axes: str = "inputs"
    linear_outputs: tuple[str, ...] = ()

    def evaluate(self, X, Y) -> np.ndarray:
        """Outputs at CoM projections (X, Y) [m], broadcast together: shape ``X.shape + (n_outputs,)``."""
        X, Y = np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float))
        b = self.coefficients
        Xe, Ye = X[..., None], Y[..., None]
        return (
            b[:, 0] + Xe * (b[:, 1] + b[:, 3] * Xe + b[:, 4] * Ye) + Ye * (b[:, 2] + b[:, 5] * Ye)
        )

    def predict(self, df: pd.DataFrame) -> pd.DataFrame:
        """Evaluates at the input columns of ``df``; DataFrame with the output columns, same index."""
        _check_columns(df, self.inputs, "predict")
        y = self.evaluate(df[self.inputs[0]].to_numpy(float), df[self.inputs[1]].to_numpy(float))
        return pd.DataFrame(y, index=df.index, columns=list(self.outputs))

    def report(self) -> pd.DataFrame:
        """Fit quality and coefficients per output (rows), columns b0..b5, r2, rms."""
        out = pd.DataFrame(
            self.coefficients, index=list(self.outputs), columns=[f"b{i}" for i in range(6)]
        )
        out["r2"] = self.r2
        out["rms"] = self.rms
        out.index.name = "output"
        return out

    def to_dict(self) -> dict:
        """JSON-ready dictionary (format ``neuromech.surrogate`` version 1)."""
        return {
            "format": _FORMAT,
            "version": 1,
            "equation": "y = b0 + b1 X + b2 Y + b3 X^2 + b4 X Y + b5 Y^2",
            "terms": list(TERMS),
            "inputs": list(self.inputs),
            "n_samples": int(self.n_samples),
            "condition": float(self.condition),
            "x_range": list(map(float, self.x_range)),
            "y_range": list(map(float, self.y_range)),
            "dropped_terms": list(self.dropped_terms),
            "axes": self.axes,
            "linear_outputs": list(self.linear_outputs),
            **({"domain": self.domain.to_dict()} if self.domain is not None else {}),
            "metadata": self.metadata,
            "outputs": {
                name: {"coefficients": [float(v) for v in c], "r2": float(r2), "rms": float(rms)}
                for name, c, r2, rms in zip(self.outputs, self.coefficients, self.r2, self.rms)
            },
        }

    def save(self, path: str | os.PathLike) -> None:
        """Writes the coefficients and fit report as JSON (floats round-trip exactly)."""
        with open(path, "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=2)
            f.write("\n")

    @classmethod
    def from_dict(cls, d: dict, source: str = "surrogate") -> Surrogate:
        """Inverse of :meth:`to_dict`; ValueError naming the missing or malformed entry."""
        if d.get("format") != _FORMAT:
            raise ValueError(f"{source}: not a neuromech surrogate (format = {d.get('format')!r})")
        if d.get("version") != 1:
            raise ValueError(f"{source}: unsupported surrogate version {d.get('version')!r}")
        try:
            outs = d["outputs"]
            coef = np.array([outs[k]["coefficients"] for k in outs], dtype=float).reshape(
                len(outs), -1
            )
            if coef.shape[1] != 6:
                raise ValueError(f"{source}: each output needs 6 coefficients, got {coef.shape[1]}")
            return cls(
                inputs=tuple(d["inputs"]),
                outputs=tuple(outs),
                coefficients=coef,
                r2=np.array([outs[k]["r2"] for k in outs], dtype=float),
                rms=np.array([outs[k]["rms"] for k in outs], dtype=float),
                n_samples=int(d["n_samples"]),
                condition=float(d["condition"]),
                x_range=tuple(d["x_range"]),
                y_range=tuple(d["y_range"]),
                metadata=dict(d.get("metadata", {})),
                dropped_terms=tuple(d.get("dropped_terms", ())),
                axes=_check_axes(d.get("axes", "inputs"), source),
                linear_outputs=tuple(d.get("linear_outputs", ())),
                domain=SurrogateDomain.from_dict(d["domain"], source) if "domain" in d else None,
            )
        except KeyError as err:
            raise ValueError(f"{source}: missing entry {err}") from None


def load_surrogate(path: str | os.PathLike) -> Surrogate:
    """Reads a surrogate written by :meth:`Surrogate.save`."""
    with open(path, encoding="utf-8") as f:
        try:
            d = json.load(f)
        except json.JSONDecodeError as err:
            raise ValueError(f"{path}: invalid JSON ({err})") from None
    return Surrogate.from_dict(d, source=os.fspath(path))


#: Coordinates in which :func:`fit_surrogate` chooses its terms.
AXES = ("inputs", "principal")


def _check_axes(axes: str, what: str) -> str:
    if axes not in AXES:
        raise ValueError(f"{what}: axes must be one of {list(AXES)}, got {axes!r}")
    return axes


def _expand_quadratic(c: np.ndarray, u: tuple[float, float, float], v: tuple[float, float, float]):
    """Coefficients in eq. 1's basis [1, X, Y, X^2, XY, Y^2] of the quadratic with coefficients
    ``c`` (6, m) in the basis [1, U, V, U^2, UV, V^2], where U = u0 + u1 X + u2 Y and V = v0 + v1 X
    + v2 Y (exact)."""
    u0, u1, u2 = u
    v0, v1, v2 = v
    T = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [u0, u1, u2, 0, 0, 0],
            [v0, v1, v2, 0, 0, 0],
            [u0 * u0, 2 * u0 * u1, 2 * u0 * u2, u1 * u1, 2 * u1 * u2, u2 * u2],
            [
                u0 * v0,
                u0 * v1 + u1 * v0,
                u0 * v2 + u2 * v0,
                u1 * v1,
                u1 * v2 + u2 * v1,
                u2 * v2,
            ],
            [v0 * v0, 2 * v0 * v1, 2 * v0 * v2, v1 * v1, 2 * v1 * v2, v2 * v2],
        ]
    )
    return T.T @ c


def _check_linear_outputs(names, outputs: Sequence[str], what: str) -> tuple[str, ...]:
    """``names`` as a tuple of output names; ValueError for a lone string or a name not in
    ``outputs``."""
    if isinstance(names, str):
        raise ValueError(
            f"{what}: linear_outputs must be a sequence of output names, got {names!r}"
        )
    names = tuple(names)
    unknown = [n for n in names if n not in outputs]
    if unknown:
        raise ValueError(
            f"{what}: linear_outputs {unknown} are not outputs; choose from {list(outputs)}"
        )
    return names


def _check_columns(df: pd.DataFrame, cols: Sequence[str], what: str) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"{what}: columns {missing} not in the table (has {list(df.columns)})")


def fit_surrogate(
    trial: pd.DataFrame,
    *,
    inputs: Sequence[str] = DEFAULT_INPUTS,
    outputs: Sequence[str] | None = None,
    time_window: tuple[float, float] | None = None,
    metadata: dict | None = None,
    min_span: float = 0.005,
    axes: str = "inputs",
    linear_outputs: Sequence[str] = (),
) -> Surrogate:
    """Least-squares fit of eq. 1 for each output column of one trial.

    ``trial``: time series (rows = samples) with the two input columns (CoM ground projection,
    default ``com_x``, ``com_z``) and the outputs (default: those of ``swing_foot_{x,y,z}``,
    ``torso_{x,y,z}`` present). ``time_window`` restricts the rows by index (seconds).
    ``min_span`` [input units, m]: the terms of an input spanning less than this are not fitted
    (see the module docstring); 0 fits all six unless an input is constant. ``axes``:
    ``"inputs"`` applies that rule to X and Y, ``"principal"`` to the samples' principal axes (U
    along their largest spread, V across; see the module docstring).
    Raises ValueError for missing columns, NaN/inf values (naming column and row), too few
    samples for the fitted terms, or a rank-deficient design
    (inputs not spanning a 2-D region).
    """
    inputs = tuple(inputs)
    if len(inputs) != 2:
        raise ValueError(f"fit_surrogate needs exactly two inputs (X, Y), got {inputs}")
    if outputs is None:
        outputs = tuple(c for c in DEFAULT_OUTPUTS if c in trial.columns)
        if not outputs:
            raise ValueError(
                f"fit_surrogate: none of the default outputs {DEFAULT_OUTPUTS} are columns; pass outputs="
            )
    outputs = tuple(outputs)
    linear_outputs = _check_linear_outputs(linear_outputs, outputs, "fit_surrogate")
    _check_columns(trial, inputs + outputs, "fit_surrogate")
    df = trial
    if time_window is not None:
        idx = np.asarray(trial.index, dtype=float)
        df = trial[(idx >= time_window[0]) & (idx <= time_window[1])]
    data = df[list(inputs + outputs)].to_numpy(dtype=float)
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ValueError(
            f"fit_surrogate: column '{(inputs + outputs)[c]}' is not finite at row {r} "
            f"(index {df.index[r]}); {int(bad.sum())} non-finite values"
        )
    X, Y, Z = data[:, 0], data[:, 1], data[:, 2:]
    if not (min_span >= 0):
        raise ValueError(f"fit_surrogate: min_span must be >= 0, got {min_span}")
    _check_axes(axes, "fit_surrogate")
    # The fit's coordinates (U, V) = R^T (X - mx, Y - my): R = I, or the inputs' principal axes
    # (the covariance's eigenvectors, largest spread first).
    P = np.column_stack([X, Y])
    mean = P.mean(axis=0) if len(P) else np.zeros(2)
    R = np.eye(2)
    if axes == "principal" and len(P) > 1:
        _, vec = np.linalg.eigh(np.cov((P - mean).T))
        R = vec[:, ::-1]
    W = (P - mean) @ R
    span = tuple(float(np.ptp(W[:, k])) if len(W) else 0.0 for k in range(2))
    flat = [span[k] < min_span or span[k] == 0 for k in range(2)]
    # Terms of eq. 1 that involve the first coordinate (1, 3, 4) or the second (2, 4, 5).
    drop = set()
    if flat[0]:
        drop |= {1, 3, 4}
    if flat[1]:
        drop |= {2, 4, 5}
    keep = [k for k in range(len(TERMS)) if k not in drop]
    n, p = data.shape[0], len(keep)
    if n <= p:
        raise ValueError(
            f"fit_surrogate: {n} samples; at least {p + 1} are needed for {p} coefficients"
        )
    # Centred and scaled coordinates (conditioning): u = U / su, v = V / sv (a flat one: none).
    scale = [1.0 if flat[k] else float(W[:, k].std()) for k in range(2)]
    D = design_matrix(W[:, 0] / scale[0], W[:, 1] / scale[1])
    A = D[:, keep]
    s = np.linalg.svd(A, compute_uv=False)
    tol = s[0] * max(A.shape) * np.finfo(float).eps
    rank = int((s > tol).sum())
    if rank < p:
        raise ValueError(
            f"fit_surrogate: rank-deficient design (rank {rank} < {p}): the CoM projection samples "
            f"do not span a 2-D region (e.g. they lie on a line or a conic); {n} samples"
        )
    # Least squares per group of outputs: all terms kept, or the linear ones of them.
    linear = np.array([o in linear_outputs for o in outputs], dtype=bool)
    c = np.zeros((len(TERMS), Z.shape[1]))
    resid = np.zeros_like(Z)
    for cols, terms in ((~linear, keep), (linear, [k for k in keep if k < 3])):
        if cols.any():
            At = D[:, terms]
            ck, *_ = np.linalg.lstsq(At, Z[:, cols], rcond=None)  # in the scaled basis
            c[np.ix_(terms, np.flatnonzero(cols))] = ck
            resid[:, cols] = Z[:, cols] - At @ ck
    # Back to eq. 1: u = (R[0, 0] (X - mx) + R[1, 0] (Y - my)) / su, v likewise with R[:, 1].
    lin = []
    for k in range(2):
        a = R[:, k] / scale[k]
        lin.append((-float(a @ mean), float(a[0]), float(a[1])))
    b = _expand_quadratic(c, lin[0], lin[1])
    ss_res = (resid**2).sum(axis=0)
    ss_tot = ((Z - Z.mean(axis=0)) ** 2).sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(ss_tot > 0, 1 - ss_res / ss_tot, np.where(ss_res == 0, 1.0, 0.0))
    return Surrogate(
        inputs=inputs,
        outputs=outputs,
        coefficients=b.T.copy(),
        r2=r2,
        rms=np.sqrt(ss_res / n),
        n_samples=n,
        condition=float(s[0] / s[-1]),
        x_range=(float(X.min()), float(X.max())),
        y_range=(float(Y.min()), float(Y.max())),
        metadata=dict(metadata or {}),
        dropped_terms=tuple(
            (TERMS if axes == "inputs" else PRINCIPAL_TERMS)[k] for k in sorted(drop)
        ),
        domain=SurrogateDomain.of_samples(X, Y),
        axes=axes,
        linear_outputs=tuple(o for o in outputs if o in linear_outputs),
    )


def trial_table(
    model,
    q: pd.DataFrame,
    *,
    swing_foot: tuple[str, object] = ("calcn_l", None),
    torso: tuple[str, object] = ("torso", None),
) -> pd.DataFrame:
    """The fitting table of one trial from its coordinates ``q`` (time x coordinates, model units).

    Columns ``com_x``, ``com_z`` (whole-body CoM projected on the ground plane, y up) and
    ``swing_foot_{x,y,z}``, ``torso_{x,y,z}``: ground positions [m] of a body station
    ``(body, station)`` (station None = the body's mass centre; default left calcaneus for
    single-leg stance on the right foot, and the torso)."""
    from .tables import task_positions

    pos = task_positions(model, q, {"com": None, "swing_foot": swing_foot, "torso": torso})
    out = pd.DataFrame({"com_x": pos["com"]["x"], "com_z": pos["com"]["z"]}, index=q.index)
    for task in ("swing_foot", "torso"):
        for a in "xyz":
            out[f"{task}_{a}"] = pos[task][a]
    return out
