"""Inverse kinematics of the shared walking trials against OpenSim's InverseKinematicsTool run in a
subprocess with the shared setup's tasks on the same files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from opensim_oracle import run_inverse_kinematics_tool

import neuromech as nm
from neuromech import io
from neuromech.tools import IKTasks, run_inverse_kinematics

TRIALS = {
    "gait10dof18musc": ("subject01.osim", "subject01_walk.trc", "walk_Setup_IK.xml", 0.0, 2.5),
    "gait2392": (
        "subject01_simbody.osim",
        "subject01_walk1.trc",
        "subject01_Setup_IK.xml",
        0.5,
        1.0,
    ),
}


@pytest.mark.opensim
@pytest.mark.parametrize("trial", sorted(TRIALS))
def test_inverse_kinematics_matches_opensim_tool(
    trial: str, opensim_data: Path, tmp_path: Path
) -> None:
    folder = opensim_data / trial
    model_file, trc, setup, t0, t1 = TRIALS[trial]
    run_inverse_kinematics_tool(
        folder / model_file, folder / setup, folder / trc, t0, t1, tmp_path / "ik.mot"
    )
    ref = io.coordinates_to_model_units(
        io.read_storage(tmp_path / "ik.mot"), nm.load_model(folder / model_file)
    )
    ours, err = run_inverse_kinematics(
        folder / model_file, folder / trc, IKTasks.from_setup(folder / setup), time_range=(t0, t1)
    )
    assert len(ours) == len(ref)
    np.testing.assert_allclose(ours.index.to_numpy(), ref.index.to_numpy(), atol=1e-6)
    assert err["converged"].all()
    model = nm.load_model(folder / model_file)
    rms = {}
    for name, rot in zip(model.coordinate_names, model.coordinate_is_rotational):
        d = ours[name].to_numpy() - ref[name].to_numpy()
        rms[name] = float(np.sqrt(np.mean(d**2)) * (180 / np.pi if rot else 1000.0))  # deg or mm
    worst = max(rms, key=rms.get)
    print(
        f"{trial}: worst coordinate {worst} RMS {rms[worst]:.2e} (deg or mm); "
        f"marker RMS error mean {err['rms_error'].mean() * 1000:.2f} mm"
    )
    # The issue asks for <= 0.1 deg per coordinate (OpenSim's own test: 0.2 deg).
    assert all(v <= 0.1 for v in rms.values()), sorted(rms.items(), key=lambda kv: -kv[1])[:5]


def test_ik_recovers_a_known_pose_from_synthetic_markers(opensim_data: Path) -> None:
    # Markers computed from a known pose are fitted back exactly (independent of OpenSim).
    folder = opensim_data / "gait10dof18musc"
    model = nm.load_model(folder / "subject01.osim")
    rng = np.random.default_rng(7)
    q_true = model.default_q + 0.15 * rng.standard_normal(model.nq)
    P = model.marker_positions(q_true)
    import pandas as pd

    cols = pd.MultiIndex.from_product([list(model.marker_names), ["x", "y", "z"]])
    df = pd.DataFrame(P.reshape(1, -1), columns=cols, index=pd.Index([0.0], name="time"))
    ours, err = run_inverse_kinematics(model, df)
    np.testing.assert_allclose(ours.iloc[0].to_numpy(), q_true, atol=1e-8)
    assert err["max_error"].iloc[0] < 1e-9


def test_ik_bad_tasks(opensim_data: Path) -> None:
    folder = opensim_data / "gait10dof18musc"
    with pytest.raises(ValueError, match="'Nose' is not a marker of model"):
        run_inverse_kinematics(
            folder / "subject01.osim", folder / "subject01_walk.trc", IKTasks({"Nose": 1.0})
        )
    with pytest.raises(ValueError, match="weight -1"):
        run_inverse_kinematics(
            folder / "subject01.osim", folder / "subject01_walk.trc", IKTasks({"Sternum": -1.0})
        )
