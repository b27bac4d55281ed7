"""ExternalLoads: reading the shared GRF setup and applying it as body forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import neuromech as nm
from neuromech import _core


def test_read_external_loads(opensim_data: Path) -> None:
    spec = _core.read_external_loads(str(opensim_data / "gait2392" / "subject01_walk1_grf.xml"))
    assert [f.applied_to_body for f in spec.forces] == ["calcn_r", "calcn_l"]
    assert spec.forces[1].force_identifier == "1_ground_force_v"
    assert spec.resolved_data_file.endswith("gait2392/subject01_walk1_grf.mot")


def test_grf_body_forces_equal_station_jacobian_transpose(opensim_data: Path) -> None:
    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    spec = _core.read_external_loads(str(d / "subject01_walk1_grf.xml"))
    table = _core.read_storage(spec.resolved_data_file)
    loads = _core.ExternalLoads(model, spec, table)
    assert loads.num_forces == 2
    rng = np.random.default_rng(3)
    q = model.default_q + 0.2 * rng.standard_normal(model.nu)
    u = rng.standard_normal(model.nu)
    qdd = rng.standard_normal(model.nu)
    row = 300
    t = table.time[row]
    f = loads.body_forces(model, q, t)
    tau_ext = model.inverse_dynamics(q, u, qdd, f)
    tau = model.inverse_dynamics(q, u, qdd)
    # Independent reference: at a sample time the spline returns the sample; the force acts at
    # the measured point (ground frame) on calcn_r / calcn_l: tau_ext = tau - sum J_p^T F - J_w^T T.
    expected = tau.copy()
    labels = list(table.labels)
    for prefix, body in (("", "calcn_r"), ("1_", "calcn_l")):
        col = [labels.index(f"{prefix}ground_force_v{a}") for a in "xyz"]
        pcol = [labels.index(f"{prefix}ground_force_p{a}") for a in "xyz"]
        tcol = [labels.index(f"{prefix}ground_torque_{a}") for a in "xyz"]
        F, p, T = table.data[row, col], table.data[row, pcol], table.data[row, tcol]
        X = model.body_transform(q, body)
        p_body = X[:3, :3].T @ (p - X[:3, 3])
        J = model.station_jacobian(q, body, p_body)
        Jw = model.frame_jacobian(q, body)[:3]
        expected -= J.T @ F + Jw.T @ T
    np.testing.assert_allclose(tau_ext, expected, rtol=1e-10, atol=1e-9)
    assert np.abs(tau_ext - tau).max() > 1.0  # the loads matter at this frame


def test_external_loads_errors(opensim_data: Path, tmp_path: Path) -> None:
    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    table = _core.read_storage(str(d / "subject01_walk1_grf.mot"))
    xml = (d / "subject01_walk1_grf.xml").read_text().replace("calcn_l", "heel_l", 1)
    (tmp_path / "grf.xml").write_text(xml)
    spec = _core.read_external_loads(str(tmp_path / "grf.xml"))
    with pytest.raises(
        ValueError, match=r"grf.xml:\d+: ExternalForce 'ExternalForce_2' applied_to_body 'heel_l'"
    ):
        _core.ExternalLoads(model, spec, table)
    xml = (
        (d / "subject01_walk1_grf.xml").read_text().replace("1_ground_force_v", "2_ground_force_v")
    )
    (tmp_path / "grf2.xml").write_text(xml)
    spec = _core.read_external_loads(str(tmp_path / "grf2.xml"))
    with pytest.raises(ValueError, match=r"has no column '2_ground_force_vx'"):
        _core.ExternalLoads(model, spec, table)
