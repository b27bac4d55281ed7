"""Inverse dynamics of the shared walking trials against OpenSim's InverseDynamicsTool (run in a
subprocess on the same files) and against OpenSim's stored reference output."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from opensim_oracle import (
    GAIT10DOF_EXPRESSION_FORCES,
    GAIT10DOF_PASSIVE_FORCES,
    run_inverse_dynamics_tool,
    with_force_elements,
)

import neuromech as nm
from neuromech import io
from neuromech.tools import lowpass_iir, pad_signal, run_inverse_dynamics

TRIALS = {
    "gait10dof18musc": (
        "subject01.osim",
        "subject01_walk_IK.mot",
        "subject01_walk_grf.xml",
        0.0,
        2.5,
    ),
    "gait2392": (
        "subject01_simbody.osim",
        "subject01_walk1_ik.mot",
        "subject01_walk1_grf.xml",
        0.4,
        1.6,
    ),
}


def _opensim_id(folder: Path, trial: str, lowpass: float, tmp: Path) -> pd.DataFrame:
    model, coords, loads, t0, t1 = TRIALS[trial]
    run_inverse_dynamics_tool(
        folder / model, folder / coords, folder / loads, lowpass, t0, t1, out_dir=tmp
    )
    return io.read_storage(tmp / "id.sto")


def _rms(a: pd.DataFrame, b: pd.DataFrame) -> pd.Series:
    common = [c for c in a.columns if c in b.columns]
    assert len(common) == len(a.columns)
    return np.sqrt(((a[common].to_numpy() - b[common].to_numpy()) ** 2).mean(axis=0))


@pytest.mark.opensim
@pytest.mark.parametrize("trial", sorted(TRIALS))
@pytest.mark.parametrize("lowpass", [6.0, -1.0])
def test_inverse_dynamics_matches_opensim_tool(
    trial: str, lowpass: float, opensim_data: Path, tmp_path: Path
) -> None:
    folder = opensim_data / trial
    model_file, coords, loads, t0, t1 = TRIALS[trial]
    ref = _opensim_id(folder, trial, lowpass, tmp_path)
    ours = run_inverse_dynamics(
        folder / model_file,
        folder / coords,
        external_loads=folder / loads,
        lowpass_hz=lowpass,
        time_range=(t0, t1),
    )
    assert ours.shape == ref.shape
    np.testing.assert_allclose(ours.index.to_numpy(), ref.index.to_numpy(), atol=1e-7)
    rms = _rms(ours, ref)
    scale = np.abs(ref.to_numpy()).max(axis=0)
    # The issue asks for <= 0.5 N m per coordinate (OpenSim's own test allows 2.0); the same
    # pipeline on the same files agrees to rounding (measured ~3e-9 N m), so hold it to 1e-6.
    assert rms.max() <= 1e-6, (
        f"per-coordinate RMS vs OpenSim: {rms.sort_values().tail(5).to_dict()}"
    )
    rel = (rms / np.maximum(scale, 1.0)).max()
    print(f"{trial} lowpass={lowpass}: max RMS {rms.max():.3g} N m, max relative {rel:.2g}")


@pytest.mark.opensim
def test_inverse_dynamics_matches_opensim_reference_output(opensim_data: Path) -> None:
    folder = opensim_data / "gait10dof18musc"
    ref = io.read_storage(folder / "reference_subject01_walk_ID.sto")
    ours = run_inverse_dynamics(
        folder / "subject01.osim",
        folder / "subject01_walk_IK.mot",
        external_loads=folder / "subject01_walk_grf.xml",
        lowpass_hz=6.0,
        time_range=(0.0, 2.5),
    )
    n = min(len(ref), len(ours))
    rms = _rms(ours.iloc[:n], ref.iloc[:n])
    # The stored output comes from another OpenSim build and setup: the 0.5 N m bound.
    assert rms.max() <= 0.5, (
        f"per-coordinate RMS vs reference_subject01_walk_ID.sto: {rms.to_dict()}"
    )
    print(f"max RMS vs reference_subject01_walk_ID.sto: {rms.max():.3g} N m")


def test_default_time_range_is_the_files_frames(opensim_data: Path) -> None:
    """time_range=None: one row per frame of the file, never the padding added for the filter."""
    folder = opensim_data / "gait10dof18musc"
    model = nm.load_model(folder / "subject01.osim")
    df = io.read_storage(folder / "subject01_walk_IK.mot")
    t = df.index.to_numpy()
    for lowpass in (6.0, -1.0):  # the file's times are not uniform to 1e-8 s: resampled axis
        tau = run_inverse_dynamics(model, df, lowpass_hz=lowpass)
        np.testing.assert_array_equal(tau.index.to_numpy(), t)
    # Uniform times (1/64 s, exact): the padded axis holds the file's frames; None gives the
    # same rows as the file's own range under OpenSim's selection, and an infinite range (an
    # OpenSim setup's default) also the padded frames, as OpenSim's tools report them.
    u = df.set_axis(pd.Index(np.arange(len(df)) / 64.0, name="time"))
    u.attrs = df.attrs
    tu = u.index.to_numpy()
    none = run_inverse_dynamics(model, u, lowpass_hz=6.0)
    own = run_inverse_dynamics(model, u, lowpass_hz=6.0, time_range=(tu[0], tu[-1]))
    wide = run_inverse_dynamics(model, u, lowpass_hz=6.0, time_range=(-np.inf, np.inf))
    np.testing.assert_array_equal(none.index.to_numpy(), tu)
    pd.testing.assert_frame_equal(none, own)
    assert len(wide) == len(tu) + 2 * (len(tu) // 2)
    assert wide.index[0] < tu[0] and wide.index[-1] > tu[-1]
    pd.testing.assert_frame_equal(wide.loc[tu[0] : tu[-1]], own)


def test_filter_and_pad_match_their_definitions() -> None:
    # Odd reflection keeps the end values and slopes.
    x = np.array([1.0, 2.0, 4.0, 7.0, 11.0])
    np.testing.assert_array_equal(pad_signal(x, 2), [-2.0, 0.0, 1, 2, 4, 7, 11, 15, 18])
    # The forward-backward 3rd-order Butterworth: unit DC gain, -6 dB (|H|^2 = 1/4... squared
    # magnitude 1/2 per pass) at the cutoff, zero phase.
    dt, fc = 0.001, 10.0
    t = np.arange(0, 4, dt)
    # Bilinear transform with prewarping: |H(f)|^2 = 1 / (1 + (tan(pi f T) / tan(pi fc T))^6) per pass.
    warped = np.tan(np.pi * 4 * fc * dt) / np.tan(np.pi * fc * dt)
    for f, expected in ((0.0, 1.0), (fc, 0.5), (4 * fc, 1 / (1 + warped**6))):
        s = np.cos(2 * np.pi * f * t)
        y = lowpass_iir(s, dt, fc)
        mid = slice(1000, 3000)
        gain = np.sqrt(2 * np.mean(y[mid] ** 2)) if f else y[mid].mean()
        assert gain == pytest.approx(expected, rel=0.02, abs=2e-4)
        if f:
            lag = np.argmax(np.correlate(y[mid], s[mid], "full")) - (len(s[mid]) - 1)
            assert lag == 0


def test_inverse_dynamics_bad_input(opensim_data: Path, tmp_path: Path) -> None:
    folder = opensim_data / "gait10dof18musc"
    model = nm.load_model(folder / "subject01.osim")
    (tmp_path / "c.mot").write_text(
        "version=1\ninDegrees=yes\nendheader\ntime\tknee\n"
        + "".join(f"{0.01 * i}\t{i}\n" for i in range(10))
    )
    with pytest.raises(ValueError, match="column 'knee' matches no coordinate"):
        run_inverse_dynamics(model, tmp_path / "c.mot")
    (tmp_path / "d.mot").write_text(
        "version=1\nendheader\ntime\tknee_angle_r\n"
        + "".join(f"{0.01 * i}\t{i}\n" for i in range(10))
    )
    with pytest.raises(ValueError, match="does not say whether angles are in degrees"):
        run_inverse_dynamics(model, tmp_path / "d.mot")
    with pytest.raises(ValueError, match="Millard2012EquilibriumMuscle.*not excluded"):
        run_inverse_dynamics(model, folder / "subject01_walk_IK.mot", forces_to_exclude=())


@pytest.mark.opensim
def test_passive_coordinate_forces_match_opensim_tool(opensim_data: Path, tmp_path: Path) -> None:
    """CoordinateLimitForce, SpringGeneralizedForce and ExpressionBasedCoordinateForce in inverse
    dynamics: OpenSim's InverseDynamicsTool on the same model and trial (which applies them) agrees to rounding, and
    the forces change the result by far more than that."""
    folder = opensim_data / "gait10dof18musc"
    model_file = with_force_elements(
        folder / "subject01.osim",
        GAIT10DOF_PASSIVE_FORCES + GAIT10DOF_EXPRESSION_FORCES,
        tmp_path / "subject01_passive.osim",
    )
    _, coords, loads, t0, t1 = TRIALS["gait10dof18musc"]
    run_inverse_dynamics_tool(
        model_file, folder / coords, folder / loads, 6.0, t0, t1, out_dir=tmp_path
    )
    ref = io.read_storage(tmp_path / "id.sto")
    model = nm.load_model(model_file)
    assert model.coordinate_force_names == [
        "knee_limit",
        "hip_limit",
        "pelvis_stop",
        "ankle_spring",
        "knee_l_expr",
        "hip_l_expr",
        "ankle_l_expr",
    ]
    kwargs = dict(external_loads=folder / loads, lowpass_hz=6.0, time_range=(t0, t1))
    ours = run_inverse_dynamics(model, folder / coords, **kwargs)
    rms = _rms(ours, ref)
    assert rms.max() <= 1e-6, f"per-coordinate RMS vs OpenSim: {rms.sort_values().tail(5)}"
    plain = run_inverse_dynamics(folder / "subject01.osim", folder / coords, **kwargs)
    effect = (ours - plain).abs().max()
    for c, at_least in (
        ("knee_angle_r_moment", 50.0),
        ("hip_flexion_r_moment", 10.0),
        ("pelvis_tx_force", 20.0),
        ("ankle_angle_r_moment", 5.0),
        ("knee_angle_l_moment", 5.0),
        ("hip_flexion_l_moment", 1.0),
        ("ankle_angle_l_moment", 1.0),
    ):
        assert effect[c] > at_least, effect.to_dict()
    assert effect["lumbar_extension_moment"] < 1e-9  # the disabled one
    # Excluded by name, the knee limit is left out (the other three kept).
    no_knee = run_inverse_dynamics(
        model, folder / coords, forces_to_exclude=["Muscles", "knee_limit"], **kwargs
    )
    diff = (no_knee - ours).abs().max()
    assert diff["knee_angle_r_moment"] > 50.0
    assert diff.drop("knee_angle_r_moment").max() < 1e-9
    # "All" excludes them all.
    every = run_inverse_dynamics(model, folder / coords, forces_to_exclude=["All"], **kwargs)
    assert (every - plain).abs().to_numpy().max() < 1e-9
    print(f"max RMS vs OpenSim with passive forces: {rms.max():.3g}; effect {effect.max():.1f}")
