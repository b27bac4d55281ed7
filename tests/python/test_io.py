"""Storage (.mot/.sto) and marker (.trc) I/O: the shared OpenSim files, round trips, bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import neuromech as nm
from neuromech import io


def test_reads_shared_ik_and_grf(opensim_data: Path) -> None:
    ik = io.read_storage(opensim_data / "gait2392" / "subject01_walk1_ik.mot")
    assert ik.shape == (211, 23) and ik.attrs["in_degrees"] is True
    assert ik.index[0] == pytest.approx(0.5) and ik.columns[0] == "pelvis_tilt"
    assert ik["pelvis_tilt"].iloc[0] == pytest.approx(4.76281529)
    grf = io.read_storage(opensim_data / "gait2392" / "subject01_walk1_grf.mot")
    assert grf.shape == (1501, 18) and grf["ground_force_vy"].iloc[0] == pytest.approx(745.4661142)
    ref = io.read_storage(opensim_data / "gait10dof18musc" / "reference_subject01_walk_ID.sto")
    assert ref.attrs["in_degrees"] is False and "knee_angle_r_moment" in ref.columns


def test_reads_shared_trc_in_meters(opensim_data: Path) -> None:
    df = io.read_trc(opensim_data / "gait2392" / "subject01_walk1.trc")
    assert df.shape == (151, 123) and df.attrs["file_units"] == "mm"
    assert df.attrs["data_rate"] == pytest.approx(60.0)
    # First sample of R.ASIS in the file: 617.247620 1055.275020 170.781980 mm.
    np.testing.assert_allclose(
        df["R.ASIS"].iloc[0], [0.61724762, 1.05527502, 0.17078198], rtol=1e-12
    )


def test_coordinates_to_model_units(opensim_data: Path) -> None:
    model = nm.load_model(opensim_data / "gait2392" / "gait2392_thelen2003muscle.osim")
    ik = io.read_storage(opensim_data / "gait2392" / "subject01_walk1_ik.mot")
    q = io.coordinates_to_model_units(ik, model)
    assert list(q.columns) == list(model.coordinate_names)
    assert q["pelvis_tilt"].iloc[0] == pytest.approx(np.deg2rad(4.76281529))
    assert q["pelvis_tx"].iloc[0] == pytest.approx(0.58952689)  # translations stay in meters
    # OpenSim 4 path-style labels map to coordinates too (gait2d reference, radians).
    model2d = nm.load_model(opensim_data / "gait2d" / "2D_gait.osim")
    ref = io.read_storage(opensim_data / "gait2d" / "referenceCoordinates.sto")
    q2 = io.coordinates_to_model_units(ref, model2d)
    assert q2.shape[1] == model2d.nq


def test_ik_report_columns_are_ignored(opensim_data: Path, tmp_path: Path) -> None:
    """arm26_InverseKinematics.mot holds the two coordinates and OpenSim's marker locations
    (<marker>_tx/_ty/_tz): the coordinates are read, the marker columns ignored and listed."""
    f = opensim_data / "arm26"
    model = nm.load_model(f / "arm26.osim")  # the file's model (arm26_v40000 lifts it 0.8 m)
    mot = io.read_storage(f / "arm26_InverseKinematics.mot")
    markers = [f"{m}_t{a}" for m in model.marker_names for a in "xyz"]
    assert io.ignored_columns(mot, model) == markers
    assert io.coordinate_columns(mot, model) == {c: c for c in model.coordinate_names}
    q = io.coordinates_to_model_units(mot, model)
    assert q.attrs["ignored_columns"] == markers
    # No version/inDegrees line: degrees (old files' convention, as OpenSim reads them).
    raw = np.loadtxt(f / "arm26_InverseKinematics.mot", skiprows=12)  # 11 header lines, then labels
    assert raw.shape == (121, 12)
    np.testing.assert_array_equal(q.index.to_numpy(), raw[:, 0])
    np.testing.assert_allclose(q.to_numpy(), np.deg2rad(raw[:, 1:3]), rtol=0, atol=1e-15)
    # The ignored columns are what they claim: the model's marker locations at those poses (the
    # max measured 1.8 mm, the file being older than the model; as radians: 0.48 m off).
    err = max(
        np.abs(model.marker_positions(q.to_numpy()[k]) - raw[k, 3:].reshape(-1, 3)).max()
        for k in range(len(q))
    )
    assert err <= 3e-3, err
    # Marker errors of OpenSim's IK report are ignored too; any other unknown column still fails.
    mot["marker_error_RMS"] = 0.01
    assert io.ignored_columns(mot, model)[-1] == "marker_error_RMS"
    assert io.coordinates_to_model_units(mot, model).shape == (121, 2)
    mot["r_wrist_tx"] = 0.0  # no marker r_wrist
    with pytest.raises(ValueError, match=r"column 'r_wrist_tx' matches no coordinate"):
        io.coordinates_to_model_units(mot, model)


def test_storage_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    df = pd.DataFrame(
        rng.standard_normal((7, 3)),
        columns=["a", "b", "c"],
        index=pd.Index(np.linspace(0, 0.6, 7), name="time"),
    )
    io.write_storage(df, tmp_path / "x.sto", in_degrees=False)
    back = io.read_storage(tmp_path / "x.sto")
    assert back.attrs["in_degrees"] is False
    np.testing.assert_array_equal(back.to_numpy(), df.to_numpy())
    np.testing.assert_array_equal(back.index.to_numpy(), df.index.to_numpy())


def test_trc_round_trip_with_gaps(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    cols = pd.MultiIndex.from_product([["A", "B"], ["x", "y", "z"]])
    df = pd.DataFrame(
        rng.standard_normal((5, 6)), columns=cols, index=pd.Index(np.arange(5) / 100.0, name="time")
    )
    df.iloc[2, 3:6] = np.nan  # marker B missing in frame 3
    io.write_trc(df, tmp_path / "m.trc", units="mm", data_rate=100.0)
    back = io.read_trc(tmp_path / "m.trc")
    assert back.attrs["file_units"] == "mm"
    np.testing.assert_allclose(back.to_numpy(), df.to_numpy(), rtol=1e-10, equal_nan=True)
    assert np.isnan(back[("B", "x")].iloc[2])


BAD_STORAGE = {
    "no_endheader": ("version=1\nnRows=1\ntime\ta\n0\t1\n", r"no 'endheader'"),
    "ragged": (
        "version=1\ninDegrees=no\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t3\n",
        r"x.sto:6: row has 2 values; expected 3",
    ),
    "time_not_increasing": (
        "version=1\ninDegrees=no\nendheader\ntime\ta\n0\t1\n0.2\t2\n0.1\t3\n",
        r"x.sto:7: time 0.1 does not increase",
    ),
    "not_a_number": (
        "version=1\ninDegrees=no\nendheader\ntime\ta\n0\tabc\n",
        r"x.sto:5: column 'a' holds 'abc'",
    ),
    "bad_degrees": ("version=1\ninDegrees=maybe\nendheader\ntime\ta\n0\t1\n", r"inDegrees=maybe"),
    "no_time": ("version=1\nendheader\nframe\ta\n0\t1\n", r"expected 'time'"),
}


@pytest.mark.parametrize("case", sorted(BAD_STORAGE))
def test_bad_storage_files(case: str, tmp_path: Path) -> None:
    text, pattern = BAD_STORAGE[case]
    (tmp_path / "x.sto").write_text(text)
    with pytest.raises(ValueError, match=pattern):
        io.read_storage(tmp_path / "x.sto")


def test_bad_trc_units_and_header(tmp_path: Path) -> None:
    head = "PathFileType\t4\t(X/Y/Z)\tm.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    (tmp_path / "m.trc").write_text(
        head + "100\t100\t1\t1\tinches\nFrame#\tTime\tA\n\tX1\tY1\tZ1\n\n1\t0\t1\t2\t3\n"
    )
    with pytest.raises(ValueError, match=r"m.trc:3: Units is 'inches'"):
        io.read_trc(tmp_path / "m.trc")
    (tmp_path / "n.trc").write_text("hello\n" * 6)
    with pytest.raises(ValueError, match=r"n.trc:1: expected 'PathFileType'"):
        io.read_trc(tmp_path / "n.trc")


def test_coordinate_table_errors(opensim_data: Path, tmp_path: Path) -> None:
    model = nm.load_model(opensim_data / "arm26" / "arm26_v40000.osim")
    (tmp_path / "a.sto").write_text(
        "version=1\nendheader\ntime\tr_shoulder_elev\tr_elbow_flex\n0\t0.1\t0.2\n"
    )
    with pytest.raises(ValueError, match=r"does not say whether angles are in degrees"):
        io.coordinates_to_model_units(io.read_storage(tmp_path / "a.sto"), model)
    (tmp_path / "b.sto").write_text(
        "version=1\ninDegrees=no\nendheader\ntime\tr_shoulder_elev\tshoulder\n0\t0.1\t0.2\n"
    )
    with pytest.raises(ValueError, match=r"column 'shoulder' matches no coordinate"):
        io.coordinates_to_model_units(io.read_storage(tmp_path / "b.sto"), model)
    (tmp_path / "c.sto").write_text(
        "version=1\ninDegrees=no\nendheader\ntime\tr_shoulder_elev\tr_elbow_flex\n0\t0.1\tnan\n"
    )
    with pytest.raises(ValueError, match=r"coordinate 'r_elbow_flex' is not finite at time 0"):
        io.coordinates_to_model_units(io.read_storage(tmp_path / "c.sto"), model)
