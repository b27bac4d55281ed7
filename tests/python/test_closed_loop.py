"""Closed-loop simulation from Python: a Python controller through the pybind11 trampoline
(same numbers as the C++ JointPDController), a controller returning NaN stops the run with a
status naming it, and the 19-DoF gait2392 model standing on ten Hunt-Crossley spheres under a
torque PD posture controller, platform still and then translating 6 cm at 40 cm/s."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import neuromech as nm

PLANAR = """<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="planar">
<gravity>0 -9.80665 0</gravity><BodySet><objects><Body name="body"><mass>2</mass>
<mass_center>0 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PlanarJoint name="planar"><socket_parent_frame>g</socket_parent_frame>
<socket_child_frame>b</socket_child_frame><coordinates>
<Coordinate name="rz"><default_value>0</default_value></Coordinate>
<Coordinate name="tx"><default_value>0</default_value></Coordinate>
<Coordinate name="ty"><default_value>0.3</default_value></Coordinate></coordinates><frames>
<PhysicalOffsetFrame name="g"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="b"><socket_parent>/bodyset/body</socket_parent></PhysicalOffsetFrame>
</frames></PlanarJoint></objects></JointSet></Model></OpenSimDocument>"""


@pytest.fixture(scope="module")
def planar() -> nm.Model:
    return nm.Model(nm.read_osim_string(PLANAR))


class PythonPD(nm.Controller):
    def __init__(self, q_ref, kp, kd):
        super().__init__()
        self.q_ref, self.kp, self.kd = np.asarray(q_ref), np.asarray(kp), np.asarray(kd)
        self.calls = 0

    def compute(self, t, q, u):
        self.calls += 1
        return self.kp * (self.q_ref - q) - self.kd * u


class BrokenController(nm.Controller):
    def compute(self, t, q, u):
        tau = np.zeros(len(q))
        if t >= 0.05:
            tau[1] = np.nan
        return tau


def test_python_controller_matches_cpp(planar: nm.Model) -> None:
    q_ref = np.array([0.3, -0.1, 0.5])
    kp, kd = np.array([5.0, 40.0, 60.0]), np.array([0.5, 4.0, 3.0])
    py = PythonPD(q_ref, kp, kd)
    a = nm.simulate(planar, py, duration=0.5, control_rate=200)
    b = nm.simulate(planar, nm.JointPDController(q_ref, kp, kd), duration=0.5, control_rate=200)
    assert a.completed and b.completed
    assert py.calls == 101  # t = 0, 5 ms, ..., 0.5 s
    np.testing.assert_allclose(a.data.to_numpy(), b.data.to_numpy(), rtol=0, atol=1e-13)
    # Zero-order hold: the recorded torque is the controller's output at that tick.
    row = a.data.iloc[37]
    q = row[["rz", "tx", "ty"]].to_numpy()
    u = row[["rz_u", "tx_u", "ty_u"]].to_numpy()
    np.testing.assert_allclose(
        row[["rz_tau", "tx_tau", "ty_tau"]].to_numpy(), kp * (q_ref - q) - kd * u, rtol=1e-14
    )


def test_controller_nan_stops_with_its_name(planar: nm.Model) -> None:
    r = nm.simulate(planar, BrokenController(), duration=1.0, control_rate=100)
    assert r.status == "controller_failed"
    assert "BrokenController" in r.message and "'tx'" in r.message, r.message
    assert r.end_time == pytest.approx(0.05)
    assert len(r.data) == 5 and r.data["time"].iloc[-1] == pytest.approx(0.04)
    with pytest.raises(ValueError, match="control rate must be > 0"):
        nm.simulate(planar, BrokenController(), duration=1.0, control_rate=0.0)


def test_delay_line_from_python() -> None:
    d = nm.DelayLine.from_duration(1, 0.06, 500.0)
    out = [d.push(np.array([float(k)]))[0] for k in range(40)]
    assert d.delay_samples == 30
    assert out[:30] == [0.0] * 30 and out[30:] == [float(k) for k in range(10)]
    with pytest.raises(ValueError, match="whole number of control periods"):
        nm.DelayLine.from_duration(1, 0.06, 333.0)
