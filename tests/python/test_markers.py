"""Virtual, synthetic and noisy markers: noise statistics against the model's parameters, .trc round trip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import signal

import neuromech as nm
from neuromech import io
from neuromech import markers as mk

FS = 100.0


def still_markers(n: int, bodies: dict[str, str]) -> pd.DataFrame:
    names = list(bodies)
    cols = pd.MultiIndex.from_product([names, ["x", "y", "z"]], names=["marker", "axis"])
    rng = np.random.default_rng(5)
    base = rng.uniform(-1, 1, len(cols))
    df = pd.DataFrame(
        np.tile(base, (n, 1)), index=pd.Index(np.arange(n) / FS, name="time"), columns=cols
    )
    df.attrs["marker_bodies"] = bodies
    return df


BODIES = {
    **{f"T{i}": "femur_r" for i in range(4)},
    **{f"S{i}": "tibia_r" for i in range(4)},
    **{f"F{i}": "calcn_r" for i in range(3)},
    "P0": "pelvis",
    "X0": "mystery_body",
}


def process_autocorrelation(model: mk.SkinArtifactModel) -> np.ndarray:
    """Normalised autocorrelation rho(k) of the artifact process (filter theory, independent of the
    generator): the zero-lag kernel g = h (*) h_rev, rho = (g (*) g) / sum g^2."""
    sos = signal.butter(model.order, model.cutoff_hz, fs=FS, output="sos")
    imp = np.zeros(int(20 * FS / model.cutoff_hz))
    imp[0] = 1
    h = signal.sosfilt(sos, imp)
    g = np.correlate(h, h, "full")
    r = np.correlate(g, g, "full")
    return r / r.max()


def test_noise_statistics_match_model() -> None:
    # The non-rigid part with a within-segment correlation (the rigid part: the next test).
    model = mk.SkinArtifactModel(rho=0.5)
    n = 30000  # 5 min at 100 Hz
    truth = still_markers(n, BODIES)
    out = mk.noisy_markers(truth, model, seed=11)
    np.testing.assert_allclose(
        out.markers.to_numpy(),
        truth.to_numpy() + out.rigid.to_numpy() + out.artifact.to_numpy() + out.noise.to_numpy(),
        rtol=0,
        atol=1e-15,
    )
    assert out.segments["T0"] == "thigh" and out.segments["X0"] == "other"
    rho_k = process_autocorrelation(model)
    s = float(np.sum(rho_k**2))  # Var(sample variance) = 2 sigma^4 s / n
    art = out.artifact
    for m, seg in out.segments.items():
        a = model.amplitude(seg)
        var = art[m].to_numpy().var(axis=0)
        z = (var - a**2) / (a**2 * np.sqrt(2 * s / n))
        assert np.all(np.abs(z) < 4.5), (m, z)
    # Within-segment correlation = rho, across segments = 0 (Bartlett: SE ~ (1 - r^2) sqrt(s / n)).
    se = np.sqrt(s / n)
    r_same = np.corrcoef(art[("T0", "x")], art[("T1", "x")])[0, 1]
    assert abs(r_same - model.rho) < 4.5 * (1 - model.rho**2) * se
    r_other = np.corrcoef(art[("T0", "x")], art[("S0", "x")])[0, 1]
    assert abs(r_other) < 4.5 * se
    # Low-frequency: the spectrum follows |H|^4 of the zero-lag Butterworth (-> < 1e-4 power above 5 fc).
    f, P = signal.welch(art[("S2", "y")].to_numpy(), fs=FS, nperseg=4096)
    assert P[f > 5 * model.cutoff_hz].sum() / P.sum() < 1e-4
    # White measurement noise: SD 0.5 mm, SE sigma / sqrt(2 N).
    w = out.noise.to_numpy().ravel()
    assert abs(w.std() - model.measurement_sd) < 4.5 * model.measurement_sd / np.sqrt(2 * w.size)
    assert abs(np.corrcoef(w[:-1], w[1:])[0, 1]) < 4.5 / np.sqrt(w.size)


def test_rigid_part_rotates_each_cluster_about_its_centroid() -> None:
    """The rigid part moves each body's markers as a rigid body about their centroid: distances
    within the cluster and the centroid are kept (1e-12), the displacement is R(theta) d - d for
    one rotation per frame (recovered by Kabsch/SVD from the displaced cluster), and theta's RMS
    per axis is the model's rotation (statistical bound), the same process for all markers of
    a body and independent between bodies; a marker alone on its body does not move."""
    model = mk.SkinArtifactModel(measurement_sd=0.0, rms={}, default_rms=0.0)
    n = 20000
    truth = still_markers(n, BODIES)
    out = mk.noisy_markers(truth, model, seed=7)
    np.testing.assert_array_equal(out.artifact.to_numpy(), 0.0)
    x = truth.to_numpy().reshape(n, -1, 3)
    y = out.markers.to_numpy().reshape(n, -1, 3)
    names = list(BODIES)
    rho_k = process_autocorrelation(model)
    se = np.sqrt(2 * float(np.sum(rho_k**2)) / n)  # relative SE of a sample variance
    angles = {}
    for body, seg in (("femur_r", "thigh"), ("tibia_r", "shank"), ("calcn_r", "foot")):
        idx = [i for i, m in enumerate(names) if BODIES[m] == body]
        cx, cy = x[:, idx].mean(axis=1), y[:, idx].mean(axis=1)
        np.testing.assert_allclose(cy, cx, rtol=0, atol=1e-12)
        dx, dy = x[:, idx] - cx[:, None], y[:, idx] - cy[:, None]
        for a in range(len(idx)):
            for b in range(a + 1, len(idx)):
                np.testing.assert_allclose(
                    np.linalg.norm(dy[:, a] - dy[:, b], axis=1),
                    np.linalg.norm(dx[:, a] - dx[:, b], axis=1),
                    rtol=0,
                    atol=1e-12,
                )
        # Kabsch: the rotation taking dx to dy in every frame, then its rotation vector.
        H = np.einsum("tmi,tmj->tij", dx, dy)
        U, _, Vt = np.linalg.svd(H)
        # A proper rotation (3 centred markers are coplanar: fix the reflection's sign).
        sign = np.sign(np.linalg.det(np.einsum("tji,tkj->tik", Vt, U)))
        Vt[:, 2, :] *= sign[:, None]
        R = np.einsum("tji,tkj->tik", Vt, U)
        np.testing.assert_allclose(np.einsum("tij,tmj->tmi", R, dx), dy, rtol=0, atol=1e-12)
        ang = np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1))
        w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
        theta = w * (ang / (2 * np.sin(np.where(ang > 0, ang, 1.0))))[:, None]
        want = model.rotation(seg)
        z = (theta.var(axis=0) - want**2) / (want**2 * se)
        assert np.all(np.abs(z) < 4.5), (body, z)
        angles[body] = theta[:, 0]
    assert abs(np.corrcoef(angles["femur_r"], angles["tibia_r"])[0, 1]) < 4.5 * se
    # P0 and X0 are alone on their bodies: no rigid motion.
    for m in ("P0", "X0"):
        np.testing.assert_array_equal(out.rigid[m].to_numpy(), 0.0)


def test_seeded_and_custom_amplitudes() -> None:
    truth = still_markers(500, BODIES)
    a = mk.noisy_markers(truth, seed=3).markers
    b = mk.noisy_markers(truth, seed=3).markers
    c = mk.noisy_markers(truth, seed=4).markers
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    assert not np.allclose(a.to_numpy(), c.to_numpy())
    quiet = mk.SkinArtifactModel(
        rms={"thigh": 0.0},
        default_rms=0.0,
        measurement_sd=0.0,
        rotation_deg={},
        default_rotation_deg=0.0,
    )
    np.testing.assert_array_equal(
        mk.noisy_markers(truth, quiet).markers.to_numpy(), truth.to_numpy()
    )
    with pytest.raises(ValueError, match="rho"):
        mk.noisy_markers(truth, mk.SkinArtifactModel(rho=1.5))
    with pytest.raises(ValueError, match="Nyquist"):
        mk.noisy_markers(truth, mk.SkinArtifactModel(cutoff_hz=60.0))
    with pytest.raises(ValueError, match="MultiIndex"):
        mk.noisy_markers(pd.DataFrame({"a": [1.0, 2.0]}))


def test_per_segment_correlation_is_per_body() -> None:
    """``rho`` by segment class: rho = 1 moves a body's markers together (their non-rigid parts are
    equal), bodies of the same class (left and right thigh) move independently, and a segment
    left out of the mapping gets independent per-marker noise (rho = 0)."""
    bodies = {
        **{f"R{i}": "femur_r" for i in range(3)},
        **{f"L{i}": "femur_l" for i in range(3)},
        **{f"S{i}": "tibia_r" for i in range(3)},
    }
    model = mk.SkinArtifactModel(
        rho={"thigh": 1.0}, rotation_deg={}, default_rotation_deg=0.0, measurement_sd=0.0
    )
    assert model.correlation("thigh") == 1.0 and model.correlation("shank") == 0.0
    n = 20000
    out = mk.noisy_markers(still_markers(n, bodies), model, seed=5)
    art = out.artifact
    for side in "RL":
        np.testing.assert_array_equal(art[f"{side}1"].to_numpy(), art[f"{side}0"].to_numpy())
    se = np.sqrt(float(np.sum(process_autocorrelation(model) ** 2)) / n)
    for a, b in (("R0", "L0"), ("S0", "S1"), ("R0", "S0")):
        r = np.corrcoef(art[(a, "x")], art[(b, "x")])[0, 1]
        assert abs(r) < 4.5 * se, (a, b, r)
    with pytest.raises(ValueError, match="segment 'shank'"):
        mk.noisy_markers(still_markers(10, bodies), mk.SkinArtifactModel(rho={"shank": -0.1}))


def test_virtual_markers_and_trc_round_trip(opensim_data: Path, tmp_path: Path) -> None:
    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    q = io.coordinates_to_model_units(io.read_storage(d / "subject01_walk1_ik.mot"), model)
    v = mk.virtual_markers(model, q)
    assert v.shape == (len(q), 3 * len(model.marker_names))
    np.testing.assert_array_equal(
        v.iloc[7].to_numpy(), model.marker_positions(q.iloc[7].to_numpy()).ravel()
    )
    assert v.attrs["marker_bodies"]["R.Heel"] == "calcn_r"
    # The IK solution puts the model's markers near the measured ones (OpenSim IK RMS ~ 1-2 cm).
    trc = io.read_trc(d / "subject01_walk1.trc")
    common = [m for m in model.marker_names if m in trc.columns.get_level_values(0)]
    meas = trc.reindex(np.round(v.index, 6), method="nearest", tolerance=1e-4)[common]
    err = np.linalg.norm((v[common].to_numpy() - meas.to_numpy()).reshape(len(v), -1, 3), axis=2)
    assert np.sqrt(np.nanmean(err**2)) < 0.03
    paths = mk.write_marker_copies(v, tmp_path, seed=2)
    syn = io.read_trc(paths["synthetic"])
    # 12 significant digits of values < 10^4 mm: rounding error <= 0.5e-8 mm = 5e-12 m.
    np.testing.assert_allclose(syn.to_numpy(), v.to_numpy(), rtol=0, atol=5.0001e-12)
    noisy = io.read_trc(paths["noisy"])
    expected = mk.noisy_markers(v, seed=2).markers
    np.testing.assert_allclose(noisy.to_numpy(), expected.to_numpy(), rtol=0, atol=5.0001e-12)
    np.testing.assert_allclose(noisy.index, v.index, atol=1e-12)
    assert 1e-3 < np.sqrt(np.mean((noisy.to_numpy() - v.to_numpy()) ** 2)) < 1e-2
