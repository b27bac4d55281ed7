"""Virtual markers from a simulation, synthetic copies and noisy copies with a skin-artifact model.

The validation of the balance study (Mansouri et al. 2017, Tables I and II) treats simulated
marker trajectories as the true movement, copies them as *synthetic* data and as *noisy* data,
runs inverse kinematics on each and compares with the simulation.

Noise model (:class:`SkinArtifactModel`; every marker, every axis of ground x/y/z):

    noisy = true + a_seg * (sqrt(rho) c_seg(t) + sqrt(1 - rho) i_marker(t)) + e(t)

- ``c_seg`` (one per segment and axis) and ``i_marker`` (one per marker and axis) are independent
  unit-variance stationary Gaussian processes: white noise low-passed by a zero-lag Butterworth
  filter (``order``, ``cutoff_hz``), scaled by the filter's exact noise gain. Soft-tissue artifact
  is a displacement of the skin relative to the bone at the frequencies of the movement, partly
  common to the markers of a segment (Leardini et al. 2005; Cappozzo et al. 1996), hence the
  low-pass and the within-segment correlation ``rho``.
- ``a_seg`` is the artifact's RMS per axis for the marker's segment (from its body name).
  Reviews report soft-tissue artifact up to 10-30 mm on the thigh and about half that on the
  shank in gait and wide-range tasks, less on the pelvis (outside deep hip flexion) and the foot
  (Leardini et al. 2005, Gait Posture 21:212; Peters et al. 2010, Gait Posture 31:1). Single-leg
  balance moves the joints by a few degrees only, so the defaults take RMS values of a few
  millimetres in the same order (thigh > pelvis = shank = torso > foot). They are a documented
  choice, not measurements: pass your own amplitudes.
- ``e`` is white Gaussian measurement noise (``measurement_sd``, default 0.5 mm per axis, the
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
    "NoisyMarkers",
    "SkinArtifactModel",
    "noise_gain",
    "noisy_markers",
    "segment_of_body",
    "synthetic_markers",
    "virtual_markers",
    "write_marker_copies",
]

#: Default artifact RMS per axis [m] by segment (see the module documentation).
DEFAULT_ARTIFACT_RMS: dict[str, float] = {
    "pelvis": 0.004,
    "thigh": 0.006,
    "shank": 0.004,
    "foot": 0.002,
    "torso": 0.004,
    "head": 0.002,
    "upper_arm": 0.005,
    "forearm": 0.003,
    "hand": 0.002,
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
    """Parameters of the noise model (module documentation): amplitudes [m] RMS per axis by segment,
    ``default_rms`` for segments not listed, band-limit ``cutoff_hz`` and filter ``order`` of the
    artifact, within-segment correlation ``rho`` in [0, 1], white ``measurement_sd`` [m]."""

    rms: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_ARTIFACT_RMS))
    default_rms: float = 0.003
    cutoff_hz: float = 2.0
    order: int = 2
    rho: float = 0.5
    measurement_sd: float = 0.0005

    def amplitude(self, segment: str) -> float:
        """Artifact RMS per axis [m] of a segment class."""
        return float(self.rms.get(segment, self.default_rms))


@dataclass
class NoisyMarkers:
    """A noisy copy and its parts: ``markers = true + artifact + noise`` (same layout as the input);
    ``segments`` maps marker -> segment class; ``model`` the parameters used."""

    markers: pd.DataFrame
    artifact: pd.DataFrame
    noise: pd.DataFrame
    segments: dict[str, str]
    model: SkinArtifactModel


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
    if not 0.0 <= model.rho <= 1.0:
        raise ValueError(f"rho must be in [0, 1], got {model.rho}")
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
    seg_names = sorted(set(segs.values()))
    rng = np.random.default_rng(seed)
    n = t.size
    common = _unit_lowpass_noise(rng, n, (len(seg_names), 3), fs, model)
    own = _unit_lowpass_noise(rng, n, (len(names), 3), fs, model)
    white = model.measurement_sd * rng.standard_normal((n, len(names), 3))
    art = np.empty((n, len(names), 3))
    for j, m in enumerate(names):
        s = seg_names.index(segs[m])
        a = model.amplitude(segs[m])
        art[:, j] = a * (np.sqrt(model.rho) * common[:, s] + np.sqrt(1 - model.rho) * own[:, j])
    cols = pd.MultiIndex.from_product([names, ["x", "y", "z"]], names=["marker", "axis"])
    truth = markers[cols].to_numpy(float)
    artifact = pd.DataFrame(art.reshape(n, -1), index=markers.index, columns=cols)
    noise = pd.DataFrame(white.reshape(n, -1), index=markers.index, columns=cols)
    noisy = pd.DataFrame(
        truth + artifact.to_numpy() + noise.to_numpy(), index=markers.index, columns=cols
    )
    noisy.attrs = dict(markers.attrs, source=f"noisy copy (seed {seed})")
    return NoisyMarkers(noisy, artifact, noise, segs, model)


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
