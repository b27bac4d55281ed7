"""Muscle-driven forward simulation (``neuromech.tools.run_forward``) against OpenSim.

* arm26 (6 Thelen2003Muscle, wrapping paths) for 1 s from ``arm26_InitialStates.sto`` driven by
  ``arm26_StaticOptimization_controls.xml``, against OpenSim 4.6's ForwardTool on the same inputs
  (subprocess, ``opensim_oracle.run_forward_oracle``). OpenSim's stored output of that run,
  ``reference_arm26_Forward_states.sto``, was made with Thelen2003Muscle_Deprecated (OpenSim's
  testForward.cpp renames the type; it checks the first and last rows within 5e-3): today's
  Thelen2003Muscle, in OpenSim 4.6 as in neuromech, is 0.12 rad (shoulder) and 0.32 rad (elbow)
  RMS away from it, which the test checks for both;
* gait10dof18musc (18 Millard2012EquilibriumMuscle, compliant damped tendons) for 0.3 s driven by
  seeded linear excitation ramps, against OpenSim's ForwardTool on the same controls file and
  initial state (a pose, the muscles at equilibrium);
* bad inputs: a control naming a missing actuator, a states file missing a column, a final time
  not after the initial time, non-finite excitations (SimulationError naming the state).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import neuromech as nm
from neuromech.tools import run_forward

pytestmark = pytest.mark.opensim

ARM_TOL = 1e-6  # rad, per-coordinate RMS vs OpenSim 4.6's ForwardTool, both at accuracy 1e-8
GAIT_Q_TOL = 1e-6  # rad or m, per-coordinate RMS vs OpenSim's ForwardTool, both at accuracy 1e-8
GAIT_A_TOL = 1e-9  # activation RMS
GAIT_LM_TOL = 1e-8  # fiber length RMS [m]


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def _write_controls(path, excitations: dict[str, tuple[float, float]], t1: float) -> None:
    """A ControlSet with a linear ramp per muscle from e0 at t = 0 to e1 at t1."""
    parts = ['<?xml version="1.0" encoding="UTF-8"?>\n<ControlSet name="ramps">\n<objects>']
    for name, (e0, e1) in excitations.items():
        parts.append(
            f'<ControlLinear name="{name}.excitation"><is_model_control>true</is_model_control>'
            "<extrapolate>true</extrapolate><use_steps>false</use_steps><x_nodes>"
            f"<ControlLinearNode><t>0</t><value>{e0!r}</value></ControlLinearNode>"
            f"<ControlLinearNode><t>{t1!r}</t><value>{e1!r}</value></ControlLinearNode>"
            "</x_nodes></ControlLinear>"
        )
    parts.append("</objects>\n</ControlSet>\n")
    path.write_text("\n".join(parts))


def _forward_from_oracle_start(model, controls, ref: pd.DataFrame, t_final: float) -> pd.DataFrame:
    """run_forward from the oracle's first recorded state, recorded at its other times."""
    return run_forward(
        model,
        controls,
        ref.iloc[[0]],
        t_final=t_final,
        report_times=ref.index.to_numpy()[1:],
        accuracy=1e-8,
    )


def test_arm26_forward_matches_opensim_forward_tool(opensim_data, tmp_path):
    from opensim_oracle import run_forward_oracle

    d = opensim_data / "arm26"
    model_path = d / "arm26_v40000.osim"
    controls = d / "arm26_StaticOptimization_controls.xml"
    model = nm.load_model(model_path)
    mdm = nm.MuscleDrivenModel(model)
    legacy = dict(zip(mdm.state_names, mdm.legacy_state_names, strict=True))
    # ForwardTool reads the initial states under their 4.x names.
    states = nm.io.read_storage(d / "arm26_InitialStates.sto")
    renamed = states.rename(columns={v: k for k, v in legacy.items()})
    sto = tmp_path / "arm26_initial_states_4x.sto"
    nm.io.write_storage(renamed, sto, in_degrees=False)
    osim = run_forward_oracle(
        {
            "model": str(model_path),
            "controls": str(controls),
            "initial_states": str(sto),
            "t_final": 1.0,
            "accuracy": 1e-8,
        }
    )
    ref = pd.DataFrame(osim["data"], columns=list(osim["labels"]), index=osim["time"]).iloc[1:]
    # From the original 3.x-named file, at OpenSim's step times.
    ours = run_forward(
        model,
        controls,
        d / "arm26_InitialStates.sto",
        t_final=1.0,
        report_times=ref.index.to_numpy(),
        accuracy=1e-8,
    )
    assert set(ours.columns) == set(ref.columns)  # OpenSim orders them per coordinate
    for col in ours.columns:
        rms = _rms(ours[col], ref[col])
        if col.endswith("/value"):
            print(f"arm26 1 s vs OpenSim 4.6 ForwardTool: {legacy[col]} RMS {rms:.2g} rad")
            assert rms <= ARM_TOL, col
        elif col.endswith("/activation"):
            assert rms <= 1e-6, col
        elif col.endswith("/fiber_length"):
            assert rms <= 1e-6, col
    assert abs(ours.iloc[-1, 1]) > 0.1  # the elbow moved
    # OpenSim's stored ForwardTool output was made with Thelen2003Muscle_Deprecated (its
    # testForward.cpp renames the type): OpenSim 4.6's Thelen2003Muscle misses it by as much as
    # neuromech does.
    std = nm.io.read_storage(d / "reference_arm26_Forward_states.sto")
    std = std[(std.index > 0) & (std.index <= 1.0)]
    for col in ours.columns[:2]:
        at = std.index.to_numpy()
        ours_rms = _rms(np.interp(at, ours.index, ours[col]), std[legacy[col]])
        osim_rms = _rms(np.interp(at, ref.index, ref[col]), std[legacy[col]])
        print(
            f"  vs stored reference (deprecated Thelen): neuromech {ours_rms:.4f}, OpenSim 4.6 {osim_rms:.4f} rad"
        )
        assert abs(ours_rms - osim_rms) <= 1e-4 * max(1.0, osim_rms)


ARM_PASSIVE_FORCES = """
<CoordinateLimitForce name="elbow_limit"><coordinate>r_elbow_flex</coordinate>
 <upper_stiffness>1</upper_stiffness><upper_limit>25</upper_limit>
 <lower_stiffness>1</lower_stiffness><lower_limit>-10</lower_limit>
 <damping>0.05</damping><transition>5</transition></CoordinateLimitForce>
<SpringGeneralizedForce name="shoulder_spring"><coordinate>r_shoulder_elev</coordinate>
 <stiffness>5</stiffness><rest_length>0.1</rest_length><viscosity>0.2</viscosity>
</SpringGeneralizedForce>
"""


def test_arm26_forward_with_passive_coordinate_forces_matches_opensim(opensim_data, tmp_path):
    """arm26 with an elbow CoordinateLimitForce (the elbow reaches 45 deg in 0.6 s without it,
    so the limit at 25 deg acts, within its 5 deg transition; the inverse dynamics test covers
    the full spring beyond it) and a shoulder
    SpringGeneralizedForce: run_forward against OpenSim's ForwardTool, which applies both."""
    from opensim_oracle import run_forward_oracle, with_force_elements

    d = opensim_data / "arm26"
    model_path = with_force_elements(
        d / "arm26_v40000.osim", ARM_PASSIVE_FORCES, tmp_path / "arm26_passive.osim"
    )
    controls = d / "arm26_StaticOptimization_controls.xml"
    model = nm.load_model(model_path)
    assert model.coordinate_force_names == ["elbow_limit", "shoulder_spring"]
    osim = run_forward_oracle(
        {
            "model": str(model_path),
            "controls": str(controls),
            "t_final": 0.6,
            "accuracy": 1e-8,
            "coordinates": {"r_shoulder_elev": 0.0, "r_elbow_flex": 0.0},
            "equilibrate": True,
            "activations": {m: 0.05 for m in nm.MuscleDrivenModel(model).muscle_names},
        }
    )
    ref = pd.DataFrame(osim["data"], columns=list(osim["labels"]), index=osim["time"])
    ours = _forward_from_oracle_start(model, controls, ref, 0.6)
    plain = _forward_from_oracle_start(nm.load_model(d / "arm26_v40000.osim"), controls, ref, 0.6)
    ref = ref.iloc[1:]
    elbow = "/jointset/r_elbow/r_elbow_flex/value"
    for col in ours.columns:
        if col.endswith("/value"):
            assert _rms(ours[col], ref[col]) <= ARM_TOL, col
    print(
        f"arm26 + passive forces 0.6 s: elbow RMS vs OpenSim {_rms(ours[elbow], ref[elbow]):.2g} "
        f"rad; peak {np.degrees(ours[elbow].max()):.1f} deg (without them "
        f"{np.degrees(plain[elbow].max()):.1f})"
    )
    # The limit acted: the elbow went past it, and not as far as without it.
    assert np.degrees(ours[elbow].max()) > 25.0
    assert np.degrees(plain[elbow].max()) > np.degrees(ours[elbow].max()) + 5.0


def test_gait10dof_forward_matches_opensim_forward_tool(opensim_data, tmp_path):
    from opensim_oracle import run_forward_oracle

    model_path = opensim_data / "gait10dof18musc" / "subject01.osim"
    model = nm.load_model(model_path)
    muscles = list(nm.MuscleDrivenModel(model).muscle_names)
    rng = np.random.default_rng(20261213)
    t_final = 0.3
    ramps = {m: (float(rng.uniform(0.05, 0.4)), float(rng.uniform(0.05, 0.6))) for m in muscles}
    controls = tmp_path / "ramps_controls.xml"
    _write_controls(controls, ramps, t_final)
    pose = {"hip_flexion_r": 0.3, "knee_angle_r": -0.4, "hip_flexion_l": -0.1, "ankle_angle_l": 0.1}
    osim = run_forward_oracle(
        {
            "model": str(model_path),
            "controls": str(controls),
            "t_final": t_final,
            "coordinates": pose,
            "activations": {m: e0 for m, (e0, _) in ramps.items()},
            "equilibrate": True,
            "accuracy": 1e-8,
            "max_step": 0.01,
        }
    )
    ref = pd.DataFrame(osim["data"], columns=list(osim["labels"]), index=osim["time"])
    # Same inputs: OpenSim's equilibrated initial state, the same controls file.
    ours = _forward_from_oracle_start(model, controls, ref, t_final)
    ref = ref.iloc[1:]
    worst = {}
    for col in ours.columns:
        rms = _rms(ours[col], ref[col])
        worst[col] = rms
        if col.endswith("/value"):
            assert rms <= GAIT_Q_TOL, (col, rms)
        elif col.endswith("/activation"):
            assert rms <= GAIT_A_TOL, (col, rms)
        elif col.endswith("/fiber_length"):
            assert rms <= GAIT_LM_TOL, (col, rms)
    q_worst = max(v for k, v in worst.items() if k.endswith("/value"))
    a_worst = max(v for k, v in worst.items() if k.endswith("/activation"))
    lm_worst = max(v for k, v in worst.items() if k.endswith("/fiber_length"))
    print(
        f"gait10dof 0.3 s: worst RMS q {q_worst:.3g}, activation {a_worst:.3g}, fiber {lm_worst:.3g}"
    )
    # The model moved (it falls and the legs swing): not a comparison of resting states.
    assert np.ptp(ours["/jointset/ground_pelvis/pelvis_ty/value"]) > 0.05


def test_bad_inputs_are_clear_errors(opensim_data, tmp_path):
    d = opensim_data / "arm26"
    model = nm.load_model(d / "arm26_v40000.osim")
    bad = tmp_path / "bad_controls.xml"
    _write_controls(bad, {"BRA": (0.2, 0.2), "DELT1": (0.1, 0.1)}, 1.0)
    with pytest.raises(
        ValueError, match="control 'DELT1.excitation': model 'arm26' has no actuator named 'DELT1'"
    ):
        run_forward(model, bad, d / "arm26_InitialStates.sto", t_final=0.1)
    states = nm.io.read_storage(d / "arm26_InitialStates.sto").drop(columns=["BRA.fiber_length"])
    with pytest.raises(ValueError, match="no column for state\\(s\\) /forceset/BRA/fiber_length"):
        run_forward(model, 0.1, states, t_final=0.1)
    ok = run_forward(model, 0.1, states, t_final=0.02, allow_missing_states=True)
    assert ok.attrs["defaulted_states"] == ["/forceset/BRA/fiber_length"]
    for t_final in (0.0, -1.0):
        with pytest.raises(ValueError, match="t_final must be after t_initial"):
            run_forward(model, 0.1, d / "arm26_InitialStates.sto", t_final=t_final)
    with pytest.raises(FileNotFoundError):
        run_forward(model, tmp_path / "none.xml", d / "arm26_InitialStates.sto", t_final=0.1)
    with pytest.raises(nm.SimulationError) as err:
        run_forward(model, lambda t: np.full(6, np.nan), d / "arm26_InitialStates.sto", t_final=0.1)
    assert err.value.quantity == "/forceset/TRIlong/activation"
    assert err.value.time == 0.0


def test_controls_from_sto_equal_the_same_control_set(opensim_data, tmp_path):
    """A controls .sto (OpenSim's ControlSet(Storage): a ControlLinear per column) drives the
    model exactly as the ControlSet .xml with the same nodes."""
    d = opensim_data / "arm26"
    model = nm.load_model(d / "arm26_v40000.osim")
    cs = nm._core.read_controls(str(d / "arm26_StaticOptimization_controls.xml"))
    times = np.array(cs.controls[0].times)
    assert all(np.array_equal(c.times, times) for c in cs.controls)
    table = pd.DataFrame(
        {c.name: c.values for c in cs.controls}, index=pd.Index(times, name="time")
    )
    sto = tmp_path / "controls.sto"
    nm.io.write_storage(table, sto, in_degrees=False)
    kw = dict(t_final=0.2, report_interval=0.05, accuracy=1e-7)
    a = run_forward(
        model, d / "arm26_StaticOptimization_controls.xml", d / "arm26_InitialStates.sto", **kw
    )
    b = run_forward(model, sto, d / "arm26_InitialStates.sto", **kw)
    np.testing.assert_allclose(b.to_numpy(), a.to_numpy(), rtol=0, atol=1e-12)


def test_gait2d_degroote_forward_matches_opensim_forward_tool(opensim_data, tmp_path):
    """2D_gait: 18 DeGrooteFregly2016Muscle (rigid tendons, tanh-smoothed activation dynamics),
    0.2 s of excitation ramps, against ForwardTool on the model without its contact forces
    (neuromech's muscle-driven dynamics applies only the muscles)."""
    from opensim_oracle import run_forward_oracle

    model_path = opensim_data / "gait2d" / "2D_gait.osim"
    model = nm.load_model(model_path)
    muscles = list(nm.MuscleDrivenModel(model).muscle_names)
    rng = np.random.default_rng(7)
    t_final = 0.2
    ramps = {m: (float(rng.uniform(0.05, 0.4)), float(rng.uniform(0.05, 0.6))) for m in muscles}
    controls = tmp_path / "ramps_controls.xml"
    _write_controls(controls, ramps, t_final)
    osim = run_forward_oracle(
        {
            "model": str(model_path),
            "controls": str(controls),
            "t_final": t_final,
            "activations": {m: e0 for m, (e0, _) in ramps.items()},
            "accuracy": 1e-8,
            "max_step": 0.01,
            "muscles_only": True,
        }
    )
    ref = pd.DataFrame(osim["data"], columns=list(osim["labels"]), index=osim["time"])
    with pytest.warns(UserWarning, match="contact force"):  # left out, as in the oracle
        ours = _forward_from_oracle_start(model, controls, ref, t_final)
    ref = ref.iloc[1:]
    # 2D_gait lists its muscles under <components>: OpenSim names their states /<muscle>/...,
    # neuromech /forceset/<muscle>/... (it does not keep where a force element was listed).
    ref.columns = [c if c.startswith("/jointset/") else "/forceset" + c for c in ref.columns]
    worst_q = max(_rms(ours[c], ref[c]) for c in ours.columns if c.endswith("/value"))
    worst_a = max(_rms(ours[c], ref[c]) for c in ours.columns if c.endswith("/activation"))
    print(f"2D_gait 0.2 s: worst RMS q {worst_q:.3g}, activation {worst_a:.3g}")
    assert worst_q <= GAIT_Q_TOL
    assert worst_a <= GAIT_A_TOL


def test_run_forward_says_it_leaves_the_contact_forces_out(opensim_data: Path) -> None:
    """2D_gait's four SmoothSphereHalfSpaceForces, which OpenSim's ForwardTool applies: the
    muscle-only forward run names them in a UserWarning (and still runs); arm26, with muscles
    only, gives none."""
    import warnings

    with pytest.warns(UserWarning, match=r"the model's 4 contact force\(s\) \(SmoothSphere"):
        df = run_forward(opensim_data / "gait2d" / "2D_gait.osim", 0.0, t_final=0.01)
    assert len(df) == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_forward(opensim_data / "arm26" / "arm26_v40000.osim", 0.0, t_final=0.01)
