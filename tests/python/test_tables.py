"""Tables I and II: numbers equal direct computation; formats; the synthetic/noisy pipeline through IK."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import neuromech as nm
from neuromech import io, tools
from neuromech import markers as mk
from neuromech import tables as tb


def frames(n: int = 50, seed: int = 0) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    rng = np.random.default_rng(seed)
    t = pd.Index(np.linspace(0, 0.49, n), name="time")
    sim = pd.DataFrame(rng.standard_normal((n, 3)), index=t, columns=["hip", "knee", "ankle"])
    a = sim + 1e-8 * rng.standard_normal((n, 3))
    b = sim + 0.02 * rng.standard_normal((n, 3))
    return sim, a, b


def test_joint_angle_table_equals_direct_computation() -> None:
    sim, a, b = frames()
    t = tb.joint_angle_rms_table(sim, {"simulated-to-synthetic": a, "simulated-to-noisy": b})
    assert list(t.index) == ["hip", "knee", "ankle"] and t.attrs["units"] == "deg"
    for name, df in (("simulated-to-synthetic", a), ("simulated-to-noisy", b)):
        for c in sim.columns:
            direct = np.degrees(np.sqrt(np.mean((df[c].to_numpy() - sim[c].to_numpy()) ** 2)))
            assert t.loc[c, name] == pytest.approx(direct, rel=1e-13)
    deg = tb.joint_angle_rms_table(np.degrees(sim), {"n": np.degrees(b)}, in_degrees=True)
    np.testing.assert_allclose(deg["n"], t["simulated-to-noisy"], rtol=1e-12)
    lab = tb.joint_angle_rms_table(
        sim, {"n": b}, coordinates=["knee"], labels={"knee": "Knee flexion"}
    )
    assert list(lab.index) == ["Knee flexion"]
    # Interpolation onto the simulated times: a finer, linear-in-time comparison is exact.
    fine_t = np.linspace(0, 0.49, 197)
    fine = pd.DataFrame({c: np.interp(fine_t, sim.index, b[c]) for c in sim.columns}, index=fine_t)
    with pytest.raises(ValueError, match="interpolate=True"):
        tb.joint_angle_rms_table(sim, {"n": fine})
    # 197 samples (49 intervals x 4 + 1) over the same span contain every simulated time.
    ti = tb.joint_angle_rms_table(sim, {"n": fine}, interpolate=True)
    np.testing.assert_allclose(ti["n"], t["simulated-to-noisy"], rtol=1e-9)
    with pytest.raises(ValueError, match="lacks coordinates"):
        tb.joint_angle_rms_table(sim, {"n": b[["hip"]]})


def test_position_table_equals_direct_computation() -> None:
    rng = np.random.default_rng(3)
    t = pd.Index(np.arange(40) / 100, name="time")
    sim = {
        k: pd.DataFrame(rng.standard_normal((40, 3)), index=t, columns=list("xyz"))
        for k in tb.DEFAULT_TASKS
    }
    noisy = {k: v + 1e-3 * rng.standard_normal((40, 3)) for k, v in sim.items()}
    tab = tb.position_rms_table(sim, {"simulated-to-noisy": noisy}, per_axis=True)
    assert tab.attrs["units"] == "m"
    for k in sim:
        d = noisy[k].to_numpy() - sim[k].to_numpy()
        assert tab.loc[k, ("simulated-to-noisy", "3-D")] == pytest.approx(
            np.sqrt(np.mean(np.sum(d**2, axis=1))), rel=1e-13
        )
        for i, ax in enumerate("xyz"):
            assert tab.loc[k, ("simulated-to-noisy", ax)] == pytest.approx(
                np.sqrt(np.mean(d[:, i] ** 2))
            )
    flat = tb.position_rms_table(sim, {"simulated-to-noisy": noisy})
    assert list(flat.columns) == ["simulated-to-noisy"]
    with pytest.raises(ValueError, match="lacks task"):
        tb.position_rms_table(sim, {"x": {"CoM": noisy["CoM"]}})


def test_formats(tmp_path: Path) -> None:
    sim, a, b = frames()
    t = tb.joint_angle_rms_table(sim, {"simulated-to-synthetic": a, "simulated-to-noisy": b})
    paths = tb.write_table(t, tmp_path / "table_I", caption="Joint-angle RMS")
    assert [p.suffix for p in paths] == [".md", ".csv", ".tex"]
    back = pd.read_csv(tmp_path / "table_I.csv", index_col=0)
    np.testing.assert_array_equal(back.to_numpy(), t.to_numpy())  # %.17g round-trips doubles
    md = (tmp_path / "table_I.md").read_text().splitlines()
    assert md[0] == "| coordinate | simulated-to-synthetic | simulated-to-noisy |"
    assert md[3].split("|")[3].strip() == format(t.loc["knee", "simulated-to-noisy"], ".3g")
    tex = (tmp_path / "table_I.tex").read_text()
    assert r"\caption{Joint-angle RMS (deg)}" in tex
    assert "hip & " + format(t.loc["hip", "simulated-to-synthetic"], ".3g") in tex
    assert r"simulated-to-synthetic" in tex and r"\bottomrule" in tex
    with pytest.raises(ValueError, match="unknown table format"):
        tb.write_table(t, tmp_path / "x", formats=["xlsx"])


def test_markdown_escapes_pipes() -> None:
    df = pd.DataFrame({"a|b": ["x | y", "z\nw"]}, index=pd.Index(["|L|", "ok"], name="q|r"))
    md = tb.to_markdown(df).splitlines()
    assert md[0] == r"| q\|r | a\|b |"
    assert md[2] == r"| \|L\| | x \| y |" and md[3] == "| ok | z w |"
    # Every row still has the header's number of cells.
    assert {len(line.replace(r"\|", "").split("|")) for line in md} == {4}


def test_latex_escapes_text_cells() -> None:
    """Strings in the index, header and cells (status messages, file names) are escaped, so the
    file compiles: each LaTeX special character becomes its escaped form."""
    df = pd.DataFrame(
        {"status": ["fell: contact group 'foot_r' 100% off {t > 1}", "ok"], "a_b": [1.5, 2.0]},
        index=pd.Index(["s1_ant#1", "x&y"], name="trial_name"),
    )
    tex = tb.to_latex(df, caption="50% $x$")
    assert r"\caption{50\% \$x\$}" in tex
    assert r"trial\_name & status & a\_b \\" in tex
    assert r"s1\_ant\#1 & fell: contact group 'foot\_r' 100\% off \{t > 1\} & 1.5 \\" in tex
    assert r"x\&y & ok & 2 \\" in tex


def test_tables_I_II_through_trc_and_ik(opensim_data: Path, tmp_path: Path) -> None:
    """Simulated motion = 50 frames of subject01 walking on the scaled gait2392: virtual markers,
    synthetic and noisy copies through .trc files, IK on each, Tables I and II."""
    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    q = io.coordinates_to_model_units(io.read_storage(d / "subject01_walk1_ik.mot"), model).iloc[
        :50
    ]
    files = mk.write_marker_copies(mk.virtual_markers(model, q), tmp_path, seed=0)
    q_syn, rep = tools.run_inverse_kinematics(model, files["synthetic"])
    q_noisy, _ = tools.run_inverse_kinematics(model, files["noisy"])
    rot = [
        c
        for c, r in zip(model.coordinate_names, model.coordinate_is_rotational)
        if r and "mtp" not in c
    ]
    comp = {"simulated-to-synthetic": q_syn, "simulated-to-noisy": q_noisy}
    t1 = tb.joint_angle_rms_table(q, comp, coordinates=rot)
    assert t1["simulated-to-synthetic"].max() <= 1e-4  # numerical-noise level (paper: ~1e-6 deg)
    noisy = t1["simulated-to-noisy"]
    assert 0.7 <= noisy.median() and noisy.max() <= 3.0  # the paper's 0.7-3.0 deg
    ref = tb.task_positions(model, q)
    t2 = tb.position_rms_table(ref, {k: tb.task_positions(model, v) for k, v in comp.items()})
    assert t2["simulated-to-synthetic"].max() <= 1e-6
    assert (1e-4 < t2["simulated-to-noisy"]).all() and (t2["simulated-to-noisy"] < 1e-2).all()
    # Task positions: CoM from the model's kernel; torso = its mass centre in ground.
    i = 17
    np.testing.assert_allclose(
        ref["CoM"].iloc[i], np.ravel(model.center_of_mass(q.iloc[i].to_numpy()))
    )
    T = model.body_transform(q.iloc[i].to_numpy(), "torso")
    np.testing.assert_allclose(
        ref["torso"].iloc[i],
        T[:3, :3] @ np.ravel(model.body_mass_center("torso")) + T[:3, 3],
        atol=1e-12,
    )
