"""Static optimization against OpenSim's StaticOptimization (AnalyzeTool run in a subprocess on
the same files) and against OpenSim's arm26 reference results: without and with muscle
physiology (Thelen2003 on gait2392 and arm26, Millard2012 on gait10dof18musc), activation RMS
<= 0.01 per muscle, joint-torque residual <= 1e-6 N m and the KKT conditions on every frame;
Ipopt equals the dedicated QP; an infeasible frame is reported and the result sealed as failed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from opensim_oracle import (
    GAIT10DOF_PASSIVE_FORCES,
    run_static_optimization_tool,
    with_force_elements,
)

from neuromech import io
from neuromech.tools import read_actuators, run_static_optimization


def opensim_static_optimization(
    tmp_path: Path,
    model: Path,
    coordinates: Path,
    *,
    t0: float,
    t1: float,
    actuators: Path | None = None,
    loads: Path | None = None,
    lowpass: float = -1.0,
    physiology: bool = True,
    step_interval: int = 1,
) -> pd.DataFrame:
    """OpenSim's StaticOptimization activations (AnalyzeTool in a subprocess)."""
    run_static_optimization_tool(
        model,
        coordinates,
        tmp_path,
        t0=t0,
        t1=t1,
        actuators=actuators,
        loads=loads,
        lowpass=lowpass,
        physiology=physiology,
        step_interval=step_interval,
        in_degrees=True,
        tolerance=1e-6,
        max_iterations=2000,
    )
    return io.read_storage(tmp_path / "so_StaticOptimization_activation.sto")


def check_frames(act: pd.DataFrame, rep: pd.DataFrame) -> None:
    """Every frame optimal, torque residual <= 1e-6 N m, KKT conditions met."""
    assert not act.attrs["failed"]
    assert (rep["status"] == "optimal").all(), rep[rep["status"] != "optimal"]
    assert rep["torque_residual"].max() <= 1e-6, rep["torque_residual"].max()
    assert rep["kkt_error"].max() <= 1e-8, rep["kkt_error"].max()


def activation_rms(ours: pd.DataFrame, ref: pd.DataFrame, min_frames: int) -> dict[str, float]:
    """Per-column RMS over the frames both have (matched on time to 1e-5 s)."""
    a = ours.set_index(np.round(ours.index.to_numpy(), 5) + 0.0)
    b = ref.set_index(np.round(ref.index.to_numpy(), 5) + 0.0)
    common = np.intersect1d(a.index, b.index)
    assert common.size >= min_frames, (common.size, a.index[:5], b.index[:5])
    a, b = a.loc[common], b.loc[common]
    return {c: float(np.sqrt(np.mean((a[c] - b[c]) ** 2))) for c in ours.columns if c in b}


def assert_muscles_within(rms: dict[str, float], muscles: list[str], tol: float, what: str) -> None:
    assert set(muscles) <= set(rms), set(muscles) - set(rms)
    worst = max(muscles, key=rms.get)
    print(f"{what}: {len(muscles)} muscles, worst {worst} RMS {rms[worst]:.2e}")
    assert all(rms[m] <= tol for m in muscles), sorted(
        ((m, rms[m]) for m in muscles), key=lambda kv: -kv[1]
    )[:5]


def gait10dof(opensim_data: Path) -> dict:
    f = opensim_data / "gait10dof18musc"
    return dict(
        model=f / "subject01.osim",
        coordinates=f / "subject01_walk_IK.mot",
        loads=f / "subject01_walk_grf.xml",
        actuators=f / "gait10dof_Reserve_Actuators.xml",
    )


@pytest.mark.opensim
@pytest.mark.parametrize("physiology", [False, True], ids=["no_physiology", "physiology"])
def test_gait10dof18musc_matches_opensim(
    opensim_data: Path, tmp_path: Path, physiology: bool
) -> None:
    g = gait10dof(opensim_data)
    t0, t1 = 0.5, 1.0
    ref = opensim_static_optimization(
        tmp_path, t0=t0, t1=t1, lowpass=6.0, physiology=physiology, **g
    )
    act, _, rep = run_static_optimization(
        g["model"],
        g["coordinates"],
        external_loads=g["loads"],
        actuators=read_actuators(g["actuators"]),
        lowpass_hz=6.0,
        time_range=(t0, t1),
        use_muscle_physiology=physiology,
    )
    check_frames(act, rep)
    rms = activation_rms(act, ref, int(0.9 * len(act)))
    assert_muscles_within(
        rms, list(act.columns[:18]), 0.01, f"gait10dof18musc physiology={physiology}"
    )


@pytest.mark.opensim
def test_gait10dof18musc_with_passive_coordinate_forces_matches_opensim(
    opensim_data: Path, tmp_path: Path
) -> None:
    """The same with CoordinateLimitForces and a SpringGeneralizedForce added (both apply them:
    the muscles carry what the passive forces do not), without muscle physiology."""
    g = gait10dof(opensim_data)
    g["model"] = with_force_elements(
        g["model"], GAIT10DOF_PASSIVE_FORCES, tmp_path / "subject01_passive.osim"
    )
    t0, t1 = 0.5, 1.0
    ref = opensim_static_optimization(tmp_path, t0=t0, t1=t1, lowpass=6.0, physiology=False, **g)
    kwargs = dict(
        external_loads=g["loads"],
        actuators=read_actuators(g["actuators"]),
        lowpass_hz=6.0,
        time_range=(t0, t1),
        use_muscle_physiology=False,
    )
    act, _, rep = run_static_optimization(g["model"], g["coordinates"], **kwargs)
    check_frames(act, rep)
    rms = activation_rms(act, ref, int(0.9 * len(act)))
    muscles = list(act.columns[:18])
    assert_muscles_within(rms, muscles, 0.01, "gait10dof18musc with passive coordinate forces")
    plain, _, _ = run_static_optimization(
        gait10dof(opensim_data)["model"], g["coordinates"], **kwargs
    )
    change = (act[muscles] - plain[muscles]).abs().max()
    print(f"  largest activation change from the passive forces: {change.max():.3f}")
    assert change.max() > 0.05  # they matter: the comparison has teeth


@pytest.mark.opensim
def test_gait2392_setup_static_optimization_matches_opensim(
    opensim_data: Path, tmp_path: Path
) -> None:
    """subject01's setup_static_optimization.xml (RRA-adjusted model and kinematics, step
    interval 10, no filter, physiology on) on 0.5..0.8 s. Deviations from the setup, which
    OpenSim 4.6 cannot run as distributed: the RRA kinematics say inDegrees=no but hold degrees
    (a copy with inDegrees=yes is used), foot_floor_loads.xml is a 1.x PrescribedForce file
    (subject01_walk1_grf.xml is the same trial's ExternalLoads), and
    gait2392_SO_weak_Residual_Actuators.xml is not distributed (the shared
    gait2392_SO_Residual_Actuators.xml is used)."""
    f = opensim_data / "gait2392"
    text = (f / "subject01_walk1_RRA_Kinematics_q.sto").read_text()
    assert "inDegrees=no" in text
    coords = tmp_path / "subject01_walk1_RRA_Kinematics_q.sto"
    coords.write_text(text.replace("inDegrees=no", "inDegrees=yes", 1))
    files = dict(
        model=f / "subject01_simbody_adjusted.osim",
        coordinates=coords,
        loads=f / "subject01_walk1_grf.xml",
        actuators=f / "gait2392_SO_Residual_Actuators.xml",
    )
    t0, t1 = 0.5, 0.8
    ref = opensim_static_optimization(tmp_path, t0=t0, t1=t1, step_interval=10, **files)
    act, _, rep = run_static_optimization(
        files["model"],
        coords,
        external_loads=files["loads"],
        actuators=files["actuators"],
        time_range=(t0, t1),
        step_interval=10,
    )
    check_frames(act, rep)
    assert act.shape[1] == 92 + len(read_actuators(files["actuators"]))
    rms = activation_rms(act, ref, len(act) - 1)
    assert_muscles_within(rms, list(act.columns[:92]), 0.01, "gait2392 setup_static_optimization")


ARM26_MUSCLES = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]


def arm26_coordinates(opensim_data: Path) -> pd.DataFrame:
    # The IK file also reports marker locations (columns that are no coordinates: dropped, as
    # OpenSim's AnalyzeTool ignores them).
    m = io.read_storage(opensim_data / "arm26" / "arm26_InverseKinematics.mot")
    return m[["r_shoulder_elev", "r_elbow_flex"]]


@pytest.mark.opensim
def test_arm26_matches_opensim(opensim_data: Path, tmp_path: Path) -> None:
    """arm26_Setup_StaticOptimization.xml (0..1 s, 6 Hz filter, physiology on) with OpenSim 4.6
    on the 4.x model file."""
    f = opensim_data / "arm26"
    ref = opensim_static_optimization(
        tmp_path,
        f / "arm26_v40000.osim",
        f / "arm26_InverseKinematics.mot",
        t0=0,
        t1=1,
        lowpass=6.0,
    )
    act, frc, rep = run_static_optimization(
        f / "arm26_v40000.osim", arm26_coordinates(opensim_data), lowpass_hz=6.0, time_range=(0, 1)
    )
    check_frames(act, rep)
    rms = activation_rms(act, ref, len(act))
    assert_muscles_within(rms, ARM26_MUSCLES, 0.01, "arm26 vs OpenSim 4.6")


@pytest.mark.opensim
def test_default_time_range_and_ik_report_columns(opensim_data: Path) -> None:
    """The arm26 IK file as it is (marker-location columns ignored) with time_range=None: one
    frame per file frame, none of the filter's padding; the same activations as the coordinate
    columns alone."""
    f = opensim_data / "arm26"
    mot = f / "arm26_InverseKinematics.mot"
    act, _, rep = run_static_optimization(f / "arm26_v40000.osim", mot, lowpass_hz=6.0)
    check_frames(act, rep)
    np.testing.assert_array_equal(act.index.to_numpy(), io.read_storage(mot).index.to_numpy())
    ref, _, _ = run_static_optimization(
        f / "arm26_v40000.osim", arm26_coordinates(opensim_data), lowpass_hz=6.0
    )
    pd.testing.assert_frame_equal(act, ref)


@pytest.mark.opensim
def test_arm26_matches_reference_files(opensim_data: Path) -> None:
    """Against reference_arm26_StaticOptimization_{activation,force}.sto. They were made by an
    older OpenSim from arm26.osim, whose minimum_activation is 0 (bounds [0, 1]; OpenSim 4.6
    rejects it, so the 4.x file is used with those bounds). OpenSim 4.6 itself differs from these
    files by up to 0.047 activation RMS (BIClong) with its default bounds; with the file's bounds
    neuromech is within 0.02 (BIClong's force per unit activation differs by ~15% from what 4.6
    computes)."""
    f = opensim_data / "arm26"
    act, frc, rep = run_static_optimization(
        f / "arm26_v40000.osim",
        arm26_coordinates(opensim_data),
        lowpass_hz=6.0,
        time_range=(0, 1),
        activation_bounds={m: (0.0, 1.0) for m in ARM26_MUSCLES},
    )
    check_frames(act, rep)
    ref_a = io.read_storage(f / "reference_arm26_StaticOptimization_activation.sto")
    ref_f = io.read_storage(f / "reference_arm26_StaticOptimization_force.sto")
    rms = activation_rms(act, ref_a, len(ref_a))
    assert_muscles_within(rms, ARM26_MUSCLES, 0.02, "arm26 vs reference activations")
    assert_muscles_within(
        {k: v for k, v in rms.items() if k != "BIClong"},
        [m for m in ARM26_MUSCLES if m != "BIClong"],
        0.01,
        "arm26 vs reference activations, BIClong aside",
    )
    frms = activation_rms(frc, ref_f, len(ref_f))
    print("arm26 force RMS vs reference [N]:", {k: round(v, 2) for k, v in frms.items()})


@pytest.mark.opensim
def test_ipopt_equals_qp(opensim_data: Path) -> None:
    g = gait10dof(opensim_data)
    kw = dict(
        external_loads=g["loads"],
        actuators=read_actuators(g["actuators"]),
        lowpass_hz=6.0,
        time_range=(0.5, 0.6),
    )
    a_qp, _, r_qp = run_static_optimization(g["model"], g["coordinates"], **kw)
    a_ip, _, r_ip = run_static_optimization(g["model"], g["coordinates"], solver="ipopt", **kw)
    assert (r_ip["status"] == "optimal").all()
    assert r_ip["torque_residual"].max() <= 1e-6
    diff = np.abs(a_qp.to_numpy() - a_ip.to_numpy()).max()
    print(f"Ipopt vs QP: max |x difference| {diff:.2e} on {len(a_qp)} frames")
    assert diff <= 1e-6
    # p = 3 moves the solution (a real exponent, not a relabelled p = 2).
    a3, _, r3 = run_static_optimization(
        g["model"], g["coordinates"], solver="ipopt", exponent=3.0, **kw
    )
    assert (r3["status"] == "optimal").all() and r3["torque_residual"].max() <= 1e-6
    assert np.abs(a3.to_numpy() - a_qp.to_numpy()).max() > 1e-3
    with pytest.raises(ValueError, match="ipopt"):
        run_static_optimization(g["model"], g["coordinates"], exponent=3.0, **kw)


@pytest.mark.opensim
def test_infeasible_frames_are_reported_and_sealed(opensim_data: Path) -> None:
    """Without the FX residual, pelvis_tx cannot be balanced: muscles apply no net force."""
    g = gait10dof(opensim_data)
    res = [a for a in read_actuators(g["actuators"]) if a.name != "FX"]
    with pytest.warns(RuntimeWarning, match="sealed as failed"):
        act, _, rep = run_static_optimization(
            g["model"],
            g["coordinates"],
            external_loads=g["loads"],
            actuators=res,
            lowpass_hz=6.0,
            time_range=(0.5, 0.55),
        )
    assert act.attrs["failed"] and rep.attrs["failed_frames"]
    bad = rep[rep["status"] != "optimal"]
    assert (bad["status"] == "infeasible").all() and len(bad) > 0
    assert bad["unmet_coordinates"].str.contains("pelvis_tx").all()
    assert (bad["torque_residual"] > 1e-3).all()
