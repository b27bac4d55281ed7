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
from neuromech.tools.inverse_kinematics import FROM_FILE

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


def _from_file_setup(folder: Path, tmp_path: Path) -> Path:
    """A copy of subject01_Setup_IK.xml whose subtalar_angle_r task is switched to from_file, with
    two more from_file tasks (knee_angle_r, a rotation; pelvis_ty, a translation) and a
    <coordinate_file> (relative to the setup) of OpenSim's IK result moved off by known offsets,
    so that the targets pull the solution away from the markers' fit."""
    ik = io.read_storage(folder / "subject01_walk1_ik.mot")
    t = ik.index.to_numpy()
    ik["subtalar_angle_r"] += 5.0 * np.sin(2 * np.pi * t)  # degrees
    ik["knee_angle_r"] += 10.0 * np.sin(2 * np.pi * 1.5 * t)
    ik["pelvis_ty"] += 0.02  # meters
    io.write_storage(ik, tmp_path / "targets.mot", in_degrees=True)
    text = (folder / "subject01_Setup_IK.xml").read_text()
    i = text.index('<IKCoordinateTask name="subtalar_angle_r">')
    j = text.index("</IKCoordinateTask>", i)
    task = text[i:j].replace(
        "<value_type>default_value</value_type>", "<value_type>from_file</value_type>"
    )
    extra = "".join(
        f'<IKCoordinateTask name="{n}"><apply>true</apply><weight>{w}</weight>'
        "<value_type>from_file</value_type><value>0</value></IKCoordinateTask>"
        for n, w in (("knee_angle_r", 5), ("pelvis_ty", 500))
    )
    text = text[:i] + extra + task + text[j:]
    text = text.replace(
        "<coordinate_file></coordinate_file>", "<coordinate_file>targets.mot</coordinate_file>"
    )
    assert text.count("from_file</value_type>") == 3 and "targets.mot" in text
    setup = tmp_path / "setup_ik_from_file.xml"
    setup.write_text(text)
    return setup


@pytest.mark.opensim
def test_from_file_coordinate_tasks_match_opensim_tool(opensim_data: Path, tmp_path: Path) -> None:
    folder = opensim_data / "gait2392"
    model_file, trc, _, t0, t1 = TRIALS["gait2392"]
    setup = _from_file_setup(folder, tmp_path)
    run_inverse_kinematics_tool(
        folder / model_file, setup, folder / trc, t0, t1, tmp_path / "ik.mot"
    )
    model = nm.load_model(folder / model_file)
    ref = io.coordinates_to_model_units(io.read_storage(tmp_path / "ik.mot"), model)
    tasks = IKTasks.from_setup(setup)
    assert tasks.coordinate_file == tmp_path / "targets.mot"
    assert {n: v for n, (_, v) in tasks.coordinate_tasks.items() if v == FROM_FILE}.keys() == {
        "subtalar_angle_r",
        "knee_angle_r",
        "pelvis_ty",
    }
    ours, err = run_inverse_kinematics(model, folder / trc, tasks, time_range=(t0, t1))
    plain, _ = run_inverse_kinematics(
        model,
        folder / trc,
        IKTasks.from_setup(folder / "subject01_Setup_IK.xml"),
        time_range=(t0, t1),
    )
    assert err["converged"].all() and len(ours) == len(ref)
    scale = {
        n: 180 / np.pi if r else 1000.0
        for n, r in zip(model.coordinate_names, model.coordinate_is_rotational)
    }
    rms = {n: float(np.sqrt(np.mean((ours[n] - ref[n]) ** 2)) * scale[n]) for n in scale}
    moved = {
        n: float(np.abs(ours[n] - plain[n]).max() * scale[n])
        for n in ("subtalar_angle_r", "knee_angle_r", "pelvis_ty")
    }
    worst = max(rms, key=rms.get)
    print(
        f"from_file tasks: worst coordinate {worst} RMS {rms[worst]:.2e} (deg or mm) vs OpenSim; "
        f"moved from the plain setup's solution by {moved} (deg or mm)"
    )
    assert all(v <= 0.1 for v in rms.values()), sorted(rms.items(), key=lambda kv: -kv[1])[:5]
    assert min(moved.values()) >= 1.0  # the file's targets act (deg or mm)


def test_from_file_bad_inputs(opensim_data: Path, tmp_path: Path) -> None:
    folder = opensim_data / "gait2392"
    model_file, trc, _, t0, t1 = TRIALS["gait2392"]
    setup = _from_file_setup(folder, tmp_path)
    text = setup.read_text()
    no_file = tmp_path / "no_file.xml"
    no_file.write_text(text.replace("<coordinate_file>targets.mot</coordinate_file>", ""))
    with pytest.raises(ValueError, match="from_file but the setup has no <coordinate_file>"):
        IKTasks.from_setup(no_file)
    tasks = IKTasks.from_setup(setup)
    model = nm.load_model(folder / model_file)
    ik = io.read_storage(tmp_path / "targets.mot")
    io.write_storage(ik.drop(columns=["knee_angle_r"]), tmp_path / "targets.mot", in_degrees=True)
    with pytest.raises(ValueError, match=r"no column for the from_file coordinate tasks \['knee"):
        run_inverse_kinematics(model, folder / trc, tasks, time_range=(t0, t1))
    io.write_storage(ik.loc[0.7:], tmp_path / "targets.mot", in_degrees=True)
    with pytest.raises(ValueError, match=r"covers 0.7.* but the IK frames span 0.5"):
        run_inverse_kinematics(model, folder / trc, tasks, time_range=(t0, t1))
