"""Virtual markers from a simulation, synthetic copies and noisy copies with a skin-artifact model.

The validation of the balance study (Mansouri et al. 2017, Tables I and II) treats simulated
marker trajectories as the true movement, copies them as *synthetic* data and as *noisy* data,
runs inverse kinematics on each and compares with the simulation.

Noise model (:class:`SkinArtifactModel`; every marker, every axis of ground x/y/z):

    noisy = true + R(theta_b(t)) (true - c_b) - (true - c_b)                    (rigid part)
                 + a_seg * (sqrt(rho) c_seg(t) + sqrt(1 - rho) i_marker(t))     (non-rigid part)
                 + e(t)                                                          (measurement)

- The rigid part rotates the markers of each body b about their centroid c_b(t) by the rotation
  vector theta_b(t) (Rodrigues), an independent process per body and axis of RMS
  ``rotation_deg[segment]``: the cluster moves as a rigid body relative to the bone. The rigid
  component is the largest part of soft-tissue artifact (Andersen et al. 2012, J Biomech 45:2173;
  Grimpampi et al. 2014, J Biomech 47:746; Dumas et al. 2014, J Biomech 47:476), and the rotation
  about the centroid (rather than a common translation) is what makes the joint angles err by
  about a degree while the segments' positions, fitted by IK through the joints, stay within
  about a millimetre: the paper's Tables I and II (0.7-3.0 deg, 0.4-0.95 mm). With the defaults
  and the default model on a 2.5 s single-leg closed loop (anterior, seeds 0-8): angles from
  0.13-0.28 deg (smallest: the swing knee) to 0.96-1.37 deg (median 0.53-0.77), CoM / torso /
  left calcaneus 0.45-0.75 / 0.73-1.09 / 0.58-0.84 mm. A common translation of the segment's
  markers (the earlier default, rho = 0.5 with 2-6 mm) gave 0.8-2.0 deg but 3.2-3.5 mm.
- Both tables at once are out of reach with this marker set and independent noise per body:
  a linear programme over the measured error variances of 61 unit sources (rotation and
  translation of each body's cluster about and along each ground axis, and white noise) gives at
  most 0.48 deg on the smallest coordinate with every 3-D position at or below 0.85 mm (0.66 deg
  with the positions per axis), and the optimal mixture itself, drawn through IK, 0.40 deg
  (``scripts/marker_noise_budget.py --check`` reproduces both). The swing
  knee's angle follows from the hip-to-ankle distance, which the pelvis and foot markers pin to
  about a millimetre (at its 86 deg of flexion a degree of knee angle changes that distance
  the most, by about 5 mm).
- ``c_seg`` (one per body and axis: a common translation of the body's markers, weighted by the
  segment's ``rho``), ``i_marker`` (one per marker and axis) and theta_b are
  independent unit-variance stationary Gaussian processes: white noise low-passed by a zero-lag
  Butterworth filter (``order``, ``cutoff_hz``), scaled by the filter's exact noise gain.
  Soft-tissue artifact moves the skin relative to the bone at the frequencies of the movement
  (Leardini et al. 2005; Cappozzo et al. 1996), hence the low-pass.
- ``a_seg`` is the non-rigid (cluster-deforming) artifact's RMS per axis for the marker's segment
  (from its body name). Reviews report soft-tissue artifact up to 10-30 mm on the thigh and about
  half that on the shank in gait and wide-range tasks, less on the pelvis (outside deep hip
  flexion) and the foot (Leardini et al. 2005, Gait Posture 21:212; Peters et al. 2010, Gait
  Posture 31:1). Single-leg balance moves the joints by a few degrees only, so the defaults take
  a few degrees of rigid rotation and millimetres of deformation, in the same order (thigh =
  shank > foot > pelvis > torso). They are a documented choice, not measurements: pass your own.
- ``e`` is white Gaussian measurement noise (``measurement_sd``, default 0.3 mm per axis, the
  order of a calibrated optoelectronic system's marker noise).

Positions are in meters, time in seconds.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import signal

from . import io

__all__ = [
    "DEFAULT_ARTIFACT_RMS",
    "DEFAULT_ROTATION_DEG",
    "NoisyMarkers",
    "SkinArtifactModel",
    "noise_gain",
    "noisy_markers",
    "segment_of_body",
    "synthetic_markers",
    "virtual_markers",
    "write_marker_copies",
]

#: Default non-rigid artifact RMS per axis [m] by segment (see the module documentation).
DEFAULT_ARTIFACT_RMS: dict[str, float] = {
    "pelvis": 0.0003,
    "thigh": 0.002,
    "shank": 0.002,
    "foot": 0.0003,
    "torso": 0.0003,
    "head": 0.0003,
    "upper_arm": 0.002,
    "forearm": 0.001,
    "hand": 0.0003,
}

#: Default rigid-rotation artifact RMS per axis [deg] by segment (see the module documentation).
DEFAULT_ROTATION_DEG: dict[str, float] = {
    "pelvis": 1.0,
    "thigh": 3.0,
    "shank": 3.0,
    "foot": 1.2,
    "torso": 0.6,
    "head": 0.6,
    "upper_arm": 3.0,
    "forearm": 2.0,
    "hand": 1.0,
}

_BODY_SEGMENTS = (
    ("pelvis", "pelvis"),
    ("sacrum", "pelvis"),
    ("femur", "thigh"),
    ("thigh", "thigh"),
    ("patella", "thigh"),
    ("tibia", "shank"),
    ("fibula", "shank"),
    ("shank", "shank"),
    ("talus", "foot"),
    ("calcn", "foot"),
    ("toes", "foot"),
    ("foot", "foot"),
    ("torso", "torso"),
    ("thorax", "torso"),
    ("lumbar", "torso"),
    ("head", "head"),
    ("humerus", "upper_arm"),
    ("ulna", "forearm"),
    ("radius", "forearm"),
    ("hand", "hand"),
)


def segment_of_body(body: str) -> str:
    """Segment class of an OpenSim body name (``femur_r`` -> ``thigh``); ``"other"`` if unknown."""
    b = body.lower()
    for key, seg in _BODY_SEGMENTS:
        if key in b:
            return seg
    return "other"


@dataclass(frozen=True)
class SkinArtifactModel:
    """Parameters of the noise model (module documentation): non-rigid amplitudes ``rms`` [m] RMS
    per axis by segment (``default_rms`` for segments not listed), rigid cluster rotations
    ``rotation_deg`` [deg] RMS per axis by segment (``default_rotation_deg``), band-limit
    ``cutoff_hz`` and filter ``order`` of the artifact, within-body correlation ``rho`` in [0, 1]
    of the non-rigid part (one number, or by segment class with 0 for segments not listed),
    white ``measurement_sd`` [m]."""

    rms: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_ARTIFACT_RMS))
    default_rms: float = 0.001
    rotation_deg: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_ROTATION_DEG))
    default_rotation_deg: float = 1.0
    cutoff_hz: float = 2.0
    order: int = 2
    rho: float | Mapping[str, float] = 0.0
    measurement_sd: float = 0.0003

    def amplitude(self, segment: str) -> float:
        """Non-rigid artifact RMS per axis [m] of a segment class."""
        return float(self.rms.get(segment, self.default_rms))

    def correlation(self, segment: str) -> float:
        """Within-segment correlation in [0, 1] of the non-rigid part of a segment class."""
        if isinstance(self.rho, Mapping):
            return float(self.rho.get(segment, 0.0))
        return float(self.rho)

    def rotation(self, segment: str) -> float:
        """Rigid cluster rotation RMS per axis [rad] of a segment class."""
        return float(np.radians(self.rotation_deg.get(segment, self.default_rotation_deg)))


@dataclass
class NoisyMarkers:
    """A noisy copy and its parts: ``markers = true + rigid + artifact + noise`` (same layout as
    the input; ``rigid``: the clusters' rotation about their centroids, ``artifact``: the
    non-rigid part); ``segments`` maps marker -> segment class; ``model`` the parameters used."""

    markers: pd.DataFrame
    artifact: pd.DataFrame
    noise: pd.DataFrame
    segments: dict[str, str]
    model: SkinArtifactModel
    rigid: pd.DataFrame


def _marker_list(df: pd.DataFrame) -> list[str]:
    if not isinstance(df.columns, pd.MultiIndex) or df.columns.nlevels != 2:
        raise ValueError(
            "marker tables need MultiIndex columns (marker, axis), as io.read_trc returns"
        )
    return list(dict.fromkeys(df.columns.get_level_values(0)))


def virtual_markers(model, q: pd.DataFrame) -> pd.DataFrame:
    """Marker trajectories of ``model`` along coordinates ``q`` (rows = time, columns = the model's
    coordinate names, model units: radians/meters). Returns the ``io.read_trc`` layout, meters,
    ground frame, with ``attrs['marker_bodies']`` (marker -> body)."""
    names = list(model.coordinate_names)
    missing = [n for n in names if n not in q.columns]
    if missing:
        raise ValueError(f"virtual_markers: q lacks coordinates {missing}")
    Q = q[names].to_numpy(float)
    if not np.all(np.isfinite(Q)):
        raise ValueError("virtual_markers: q contains non-finite values")
    P = np.stack([np.asarray(model.marker_positions(row)) for row in Q])  # (T, M, 3)
    markers = list(model.marker_names)
    cols = pd.MultiIndex.from_product([markers, ["x", "y", "z"]], names=["marker", "axis"])
    t = np.asarray(q.index, dtype=float)
    df = pd.DataFrame(P.reshape(len(Q), -1), index=pd.Index(t, name="time"), columns=cols)
    rate = (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else 0.0
    df.attrs.update(
        units="m",
        data_rate=rate,
        marker_bodies={m.name: m.body for m in model.spec.markers},
        source="virtual markers",
    )
    return df


def synthetic_markers(markers: pd.DataFrame) -> pd.DataFrame:
    """The synthetic copy: the simulated trajectories unchanged (an independent deep copy)."""
    _marker_list(markers)
    out = markers.copy(deep=True)
    out.attrs = dict(markers.attrs, source="synthetic copy")
    return out


def _unit_lowpass_noise(
    rng, n: int, shape: tuple, fs: float, model: SkinArtifactModel
) -> np.ndarray:
    """Stationary unit-variance low-pass Gaussian noise, (n,) + shape. Forward-backward filtering of
    white noise with warm-up margins discarded; variance normalised by the exact noise gain
    sum_k g[k]^2, g = autocorrelation of the single-pass impulse response."""
    sos = signal.butter(model.order, model.cutoff_hz, btype="lowpass", fs=fs, output="sos")
    pad = int(np.ceil(8.0 * fs / model.cutoff_hz))
    w = rng.standard_normal((n + 2 * pad,) + shape)
    y = signal.sosfilt(sos, signal.sosfilt(sos, w, axis=0)[::-1], axis=0)[::-1][pad : pad + n]
    return y / np.sqrt(noise_gain(fs, model))


def noise_gain(fs: float, model: SkinArtifactModel) -> float:
    """Variance of the zero-lag filtered unit white noise (no margins): sum_k g[k]^2."""
    sos = signal.butter(model.order, model.cutoff_hz, btype="lowpass", fs=fs, output="sos")
    L = int(np.ceil(16.0 * fs / model.cutoff_hz))
    imp = np.zeros(L)
    imp[0] = 1.0
    h = signal.sosfilt(sos, imp)
    g = np.correlate(h, h, mode="full")
    return float(np.dot(g, g))


def noisy_markers(
    markers: pd.DataFrame,
    model: SkinArtifactModel | None = None,
    *,
    marker_bodies: Mapping[str, str] | None = None,
    seed: int = 0,
) -> NoisyMarkers:
    """Noisy copy of marker trajectories (``io.read_trc`` layout, meters, uniform time).

    ``marker_bodies`` (marker -> body name) defaults to ``markers.attrs['marker_bodies']`` (set by
    :func:`virtual_markers`); markers without a body get ``model.default_rms``. Seeded:
    the same seed gives the same noise. NaN samples stay NaN.
    """
    model = model or SkinArtifactModel()
    names = _marker_list(markers)
    t = np.asarray(markers.index, dtype=float)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("noisy_markers: time must be strictly increasing with >= 2 frames")
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("noisy_markers: frames must be uniformly sampled")
    fs = 1.0 / dt.mean()
    if not 0 < model.cutoff_hz < fs / 2:
        raise ValueError(f"artifact cut-off {model.cutoff_hz} Hz must be below Nyquist {fs / 2} Hz")
    bodies = dict(marker_bodies or markers.attrs.get("marker_bodies") or {})
    segs = {m: segment_of_body(bodies[m]) if m in bodies else "other" for m in names}
    for seg in sorted(set(segs.values())):
        if not 0.0 <= model.correlation(seg) <= 1.0:
            raise ValueError(
                f"rho of segment '{seg}' must be in [0, 1], got {model.correlation(seg)}"
            )
    # Clusters: the markers of one body (a marker without a body is its own cluster).
    clusters: dict[str, list[int]] = {}
    for j, m in enumerate(names):
        clusters.setdefault(bodies.get(m, f"marker:{m}"), []).append(j)
    cluster_of = {j: k for k, idx in enumerate(clusters.values()) for j in idx}
    rng = np.random.default_rng(seed)
    n = t.size
    common = _unit_lowpass_noise(rng, n, (len(clusters), 3), fs, model)
    own = _unit_lowpass_noise(rng, n, (len(names), 3), fs, model)
    white = model.measurement_sd * rng.standard_normal((n, len(names), 3))
    art = np.empty((n, len(names), 3))
    for j, m in enumerate(names):
        a, r = model.amplitude(segs[m]), model.correlation(segs[m])
        art[:, j] = a * (np.sqrt(r) * common[:, cluster_of[j]] + np.sqrt(1 - r) * own[:, j])
    cols = pd.MultiIndex.from_product([names, ["x", "y", "z"]], names=["marker", "axis"])
    truth = markers[cols].to_numpy(float)
    # Rigid part: each cluster rotated about its centroid (a single marker's rotation moves nothing).
    xyz = truth.reshape(n, len(names), 3)
    rigid = np.zeros_like(xyz)
    theta = _unit_lowpass_noise(rng, n, (len(clusters), 3), fs, model)
    for k, idx in enumerate(clusters.values()):
        th = model.rotation(segs[names[idx[0]]]) * theta[:, k]  # (n, 3) [rad]
        d = xyz[:, idx] - np.nanmean(xyz[:, idx], axis=1, keepdims=True)
        rigid[:, idx] = np.einsum("tij,tmj->tmi", _rotation_matrices(th), d) - d
    rigid_df = pd.DataFrame(rigid.reshape(n, -1), index=markers.index, columns=cols)
    artifact = pd.DataFrame(art.reshape(n, -1), index=markers.index, columns=cols)
    noise = pd.DataFrame(white.reshape(n, -1), index=markers.index, columns=cols)
    noisy = pd.DataFrame(
        truth + rigid_df.to_numpy() + artifact.to_numpy() + noise.to_numpy(),
        index=markers.index,
        columns=cols,
    )
    noisy.attrs = dict(markers.attrs, source=f"noisy copy (seed {seed})")
    return NoisyMarkers(noisy, artifact, noise, segs, model, rigid_df)


def _rotation_matrices(theta: np.ndarray) -> np.ndarray:
    """Rodrigues: rotation matrices (n, 3, 3) of rotation vectors theta (n, 3) [rad]."""
    angle = np.linalg.norm(theta, axis=1)
    safe = np.where(angle > 0, angle, 1.0)
    k = theta / safe[:, None]
    K = np.zeros((len(theta), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def write_marker_copies(
    markers: pd.DataFrame,
    folder: str | os.PathLike,
    *,
    model: SkinArtifactModel | None = None,
    seed: int = 0,
    units: str = "mm",
    stem: str = "markers",
) -> dict[str, Path]:
    """Writes ``{stem}_synthetic.trc`` and ``{stem}_noisy.trc`` into ``folder`` (created) via
    :func:`neuromech.io.write_trc`; returns their paths by kind."""
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    out = {"synthetic": d / f"{stem}_synthetic.trc", "noisy": d / f"{stem}_noisy.trc"}
    io.write_trc(synthetic_markers(markers), out["synthetic"], units=units)
    io.write_trc(noisy_markers(markers, model, seed=seed).markers, out["noisy"], units=units)
    return out
