"""neuromech.robustness: the nominal controller and surrogates on bodies varied by the default
model's variation functions, run as a sweep (worker processes), with its table, figure and
command line."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from neuromech import balance, cli, experiment, robustness
from neuromech.surrogate import Surrogate

AFTER = 0.5  # s of closed loop after the onset (short: the runs are checked, not the recovery)


@pytest.fixture(scope="module")
def sweep_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("robustness")
    lines: list[str] = []
    res = robustness.run_robustness(
        out,
        variations=["masses", "pelvis_width"],
        levels=[0.2],
        after=AFTER,
        muscle_driven=False,
        max_workers=2,
        progress=lines.append,
    )
    return res, out, lines


def test_anchored_surrogate_starts_at_the_bodys_task_positions() -> None:
    """The intercepts move the surfaces so that at the varied body's starting CoM they give its
    starting swing-foot and torso positions; the slopes and curvatures are the fitted ones."""
    rng = np.random.default_rng(3)
    outputs = tuple(f"{t}_{a}" for t in ("swing_foot", "torso") for a in "xyz")
    s = Surrogate(
        inputs=("com_x", "com_z"),
        outputs=outputs,
        coefficients=rng.normal(scale=0.1, size=(6, 6)),
        r2=np.ones(6),
        rms=np.zeros(6),
        n_samples=10,
        condition=1.0,
        x_range=(0.0, 0.1),
        y_range=(0.0, 0.1),
    )
    setup = balance.single_leg_setup(balance.SUBJECT_1, overrides={"variations": {"lengths": 0.1}})
    a = robustness.anchored_surrogate(s, setup)
    m, q0 = setup.model, setup.q0
    com = np.asarray(m.center_of_mass(q0))
    want = [
        m.station_position(q0, *experiment.TASK_POINTS["swing foot"]),
        m.station_position(q0, *experiment.TASK_POINTS["torso"]),
    ]
    np.testing.assert_allclose(a.evaluate(com[0], com[2]), np.ravel(want), atol=1e-12)
    np.testing.assert_array_equal(a.coefficients[:, 1:], s.coefficients[:, 1:])
    assert s.coefficients is not a.coefficients
    with pytest.raises(ValueError, match=r"other outputs \['pelvis_x'\]"):
        robustness.anchored_surrogate(
            Surrogate(**{**vars(s), "outputs": ("pelvis_x", *outputs[1:])}), setup
        )


def test_the_sweep_table(sweep_run) -> None:
    """One row per body: the nominal one first, then each variation; the masses variation
    carries 1.2 x 68 kg (the variation function's definition), pelvis width keeps the mass; the
    rows ran in other processes yet equal the same case run here."""
    res, out, lines = sweep_run
    t = res.table
    assert list(t.parameter) == ["nominal", "masses", "pelvis_width"]
    assert list(t.level) == [0.0, 0.2, 0.2]
    assert (t.status == "ok").all(), t.error.tolist()
    np.testing.assert_allclose(t.total_mass_kg, [68.0, 81.6, 68.0], rtol=1e-12)
    assert t.completed.all()
    np.testing.assert_allclose(t.end_time_s, 0.5 + AFTER, rtol=1e-9)
    assert (t.min_cop_margin_m > 0).all() and (t.max_com_excursion_m < 0.06).all()
    # Against the nominal body's CoM trace (computed in this process first): the nominal row,
    # rerun in a worker, by exactly 0; the varied bodies by something.
    assert t.com_rms_vs_nominal_m[0] == 0.0 and t.com_max_vs_nominal_m[0] == 0.0
    assert (t.com_rms_vs_nominal_m[1:] > 0).all()
    assert (t.com_max_vs_nominal_m >= t.com_rms_vs_nominal_m).all()
    # The CSV is the table; the progress says what ran.
    back = pd.read_csv(out / "robustness.csv", index_col=0)
    np.testing.assert_allclose(back.max_com_excursion_m, t.max_com_excursion_m, rtol=1e-12)
    assert lines[0].startswith("robustness: nominal reference trial (+6 cm, seed 0)")
    assert lines[1] == "robustness: nominal closed loop (the reference of every row)"
    assert any("(pelvis_width +0.2): ok in" in ln for ln in lines)
    assert lines[-1].startswith("robustness: 3 of 3 closed loops completed")
    # The same case here, serially.
    case = {
        "subject": balance.SUBJECT_1,
        "translation": 0.06,
        "onset": 0.5,
        "duration": 0.5 + AFTER,
        "config": experiment.default_config(0.06),
        "surrogate": res.surrogate,
        "muscle_driven": False,
    }
    reference = robustness.com_trace("nominal", 0.0, **case)
    row = robustness.closed_loop_case("masses", 0.2, reference=reference, **case)
    for k, v in row.items():
        assert t.loc[1, k] == (pytest.approx(v, rel=1e-12) if isinstance(v, float) else v), k


def test_a_resumed_sweep_reuses_its_closed_loops(sweep_run, tmp_path: Path) -> None:
    """The same settings again with resume: the trial and surrogate are made again (the same),
    every closed loop comes from the CSV; with another translation none does."""
    res, out, _ = sweep_run
    lines: list[str] = []
    kwargs = dict(variations=["masses", "pelvis_width"], levels=[0.2], after=AFTER,
                  muscle_driven=False, max_workers=2, resume=True, figures=False)  # fmt: skip
    again = robustness.run_robustness(out, progress=lines.append, **kwargs)
    assert "resumed 3 of 3 cases from" in "\n".join(lines)
    cols = ["parameter", "level", "case_id", "completed", "com_rms_vs_nominal_m"]
    pd.testing.assert_frame_equal(again.table[cols], res.table[cols], check_dtype=False)
    lines.clear()
    other = robustness.run_robustness(
        out, translation=-0.06, progress=lines.append, **{**kwargs, "levels": [0.1]}
    )
    assert not any(ln.startswith("resumed") for ln in lines)
    assert set(other.table.case_id).isdisjoint(res.table.case_id)


def test_varied_bones_get_fitted_tendons(sweep_run) -> None:
    """Thigh -10% / shank +10%, muscle-driven, 0.3 s after the onset: with the tendons fitted to
    the bones static optimization needs no reserve to speak of; with the nominal body's tendons
    (the variation keeps the muscle parameters) the stretched muscles' passive forces need
    reserves of the order of 1e5 N m (measured 2.1e5)."""
    res, _, _ = sweep_run
    case = dict(subject=balance.SUBJECT_1, translation=0.06, onset=0.5, duration=0.8,
                config=experiment.default_config(0.06), surrogate=res.surrogate)  # fmt: skip
    fit = robustness.closed_loop_case("thigh_shank", -0.1, **case)
    keep = robustness.closed_loop_case("thigh_shank", -0.1, fit_tendons=False, **case)
    assert fit["completed"] and fit["so_failures"] == 0 and fit["max_reserve_Nm"] < 1.0
    assert keep["max_reserve_Nm"] > 1e4


def test_a_controller_that_does_not_know_the_body_changed(sweep_run) -> None:
    """controller_model="nominal": the controller, its surrogate anchoring and its static
    optimization use the nominal subject's model on the varied plant. Bones 10% longer: its own
    muscle paths at the plant's pose need no reserve to speak of (mixing its paths with the
    plant's kinematics needed 4.7e8 N m). All masses +30%: the controller that thinks the body
    30% lighter lets it fall after the onset, the one with the body's own model does not."""
    res, _, _ = sweep_run
    case = dict(subject=balance.SUBJECT_1, translation=0.06, onset=0.5, duration=0.6,
                config=experiment.default_config(0.06), surrogate=res.surrogate)  # fmt: skip
    longer = robustness.closed_loop_case("lengths", 0.1, controller_model="nominal", **case)
    assert longer["controller_model"] == "nominal" and longer["completed"]
    assert longer["so_failures"] == 0 and longer["max_reserve_Nm"] < 1.0
    case["duration"] = 1.5
    blind = robustness.closed_loop_case("masses", 0.3, controller_model="nominal", **case)
    own = robustness.closed_loop_case("masses", 0.3, **case)
    assert own["controller_model"] == "varied" and own["completed"]
    assert blind["loop_status"] == "fell" and 0.5 < blind["end_time_s"] < 1.5
    with pytest.raises(
        ValueError, match=r"controller_model must be one of \('varied', 'nominal'\)"
    ):
        robustness.closed_loop_case("masses", 0.3, controller_model="plant", **case)


def test_a_shorter_leg_flexes_more_to_lift_its_foot(sweep_run) -> None:
    """All lengths -30%: with the experiment's swing leg the foot is 6.3 cm up at 1.0 rad of hip
    flexion; with the knee at -2.0 rad it clears 10 cm and the loop runs. The nominal body keeps
    the experiment's pose."""
    res, _, _ = sweep_run
    case = dict(subject=balance.SUBJECT_1, translation=0.06, onset=0.5, duration=0.8,
                config=experiment.default_config(0.06), surrogate=res.surrogate,
                muscle_driven=False)  # fmt: skip
    row = robustness.closed_loop_case("lengths", -0.3, **case)
    assert (row["swing_hip_flexion_rad"], row["swing_knee_angle_rad"]) == (1.0, -2.0)
    assert row["completed"]
    assert list(res.table.swing_hip_flexion_rad) == [0.7, 0.7, 0.7]
    assert list(res.table.swing_knee_angle_rad) == [-1.5, -1.5, -1.5]


def test_the_sweep_figure(sweep_run) -> None:
    from matplotlib.image import imread

    from neuromech.plots import robustness_figure

    res, out, _ = sweep_run
    assert imread(out / "robustness.png").std() > 0.05
    fig = robustness_figure(res.table)
    left, right = fig.axes
    t = res.table
    lines = {ln.get_label(): ln for ln in left.lines}
    # Each variation's line runs through the nominal row at level 0.
    assert lines["masses (completed)"].get_xdata().tolist() == [0.0, 20.0]
    np.testing.assert_allclose(lines["masses"].get_ydata(), 1e3 * t.com_rms_vs_nominal_m[[0, 1]])
    margins = {ln.get_label(): ln for ln in right.lines}["pelvis_width"].get_ydata()
    np.testing.assert_allclose(margins, 1e2 * t.min_cop_margin_m[[0, 2]])
    assert lines["masses (no run)"].get_xdata().size == 0
    # A case that did not run is a tick at its level, one that did not complete a cross at the
    # top, both off the line.
    lost = t.copy()
    lost.loc[2, "status"] = "failed"
    lost.loc[1, "completed"] = False
    lines = {ln.get_label(): ln for ln in robustness_figure(lost).axes[0].lines}
    assert lines["pelvis_width (no run)"].get_xdata().tolist() == [20.0]
    assert lines["pelvis_width"].get_xdata().tolist() == [0.0]
    assert lines["masses (not completed)"].get_xydata().tolist() == [[20.0, 0.97]]
    assert lines["masses"].get_xdata().tolist() == [0.0]
    # The title says whose model the controller used.
    assert "the controller on each body's own model" in fig.get_suptitle()
    blind = t.assign(controller_model="nominal")
    assert "the controller on the nominal model" in robustness_figure(blind).get_suptitle()
    with pytest.raises(ValueError, match="lacks columns"):
        robustness_figure(t.drop(columns=["completed"]))


def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ValueError, match=r"unknown variations \['arms'\]"):
        robustness.run_robustness(tmp_path, variations=["arms"])
    with pytest.raises(ValueError, match="levels must be finite and non-zero"):
        robustness.run_robustness(tmp_path, levels=[0.1, 0.0])
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", "--variations", "arms"])
    assert e.value.code == 2 and "invalid choice: 'arms'" in capsys.readouterr().err


def test_command_line_when_the_nominal_trial_falls(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A nominal trial that falls: exit status 1 and why, no traceback, no sweep."""
    from neuromech import reference_trials

    def fell(out_dir, name, **kwargs):
        return SimpleNamespace(status="fell", end_time=1.25, message="the pelvis dropped")

    monkeypatch.setattr(reference_trials, "generate_trial", fell)
    assert cli.main(["sweep", "--out", str(tmp_path), "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "the nominal reference trial ended 'fell' at 1.25 s (the pelvis dropped)" in err
    assert not (tmp_path / "robustness.csv").exists()


def test_a_sweep_whose_every_case_fails(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every closed loop raising: rows with the error, "0 of 2 completed", no figure, exit 0 (the
    sweep ran); before, the count read a column such a table lacks and raised KeyError."""

    def broken(**kwargs):
        raise RuntimeError("no single-leg pose")

    monkeypatch.setattr(robustness, "closed_loop_case", broken)
    argv = ["sweep", "--out", str(tmp_path), "--variations", "inertias", "--levels", "-0.1"]
    argv += ["--after", "0.3", "--applied-torques", "--workers", "1"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "robustness: no figure (no closed loop returned its outcome" in out
    assert "robustness: 0 of 2 closed loops completed" in out
    assert "case 1 (inertias -0.1): RuntimeError: no single-leg pose" in out
    t = pd.read_csv(tmp_path / "robustness.csv", index_col=0)
    assert list(t.status) == ["failed", "failed"] and not (tmp_path / "robustness.png").exists()


def test_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """neuromech sweep in this process (--workers 1): the table printed and written."""
    argv = ["sweep", "--out", str(tmp_path), "--variations", "inertias", "--levels", "-0.1"]
    argv += ["--after", "0.3", "--applied-torques", "--workers", "1", "--no-figures"]
    argv += ["--controller-model", "nominal"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "case 2/2 (inertias -0.1): ok in" in out
    assert "| 1 | inertias | -0.1 | ok | nominal | True | completed |" in out
    t = pd.read_csv(tmp_path / "robustness.csv", index_col=0)
    assert (
        list(t.parameter) == ["nominal", "inertias"] and not (tmp_path / "robustness.png").exists()
    )


def test_command_line_with_a_controller_configuration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """neuromech sweep --config: the file's gains drive the nominal trial and every closed loop
    (written back as OUT/controller.toml; the closed loops differ from the default's), the keys it
    leaves out keep the experiment's; a bad key is exit status 2 naming the file's line."""
    from neuromech import config

    argv = ["sweep", "--variations", "inertias", "--levels", "-0.1", "--after", "0.3"]
    argv += ["--applied-torques", "--workers", "1", "--no-figures"]
    toml = tmp_path / "stiff.toml"
    toml.write_text("[controller]\nkd = 6.0\nposture_kp = 150.0\n", encoding="utf-8")
    assert cli.main([*argv, "--out", str(tmp_path / "default")]) == 0
    assert cli.main([*argv, "--out", str(tmp_path / "stiff"), "--config", str(toml)]) == 0
    assert f"controller configuration from {toml}" in capsys.readouterr().out
    base = experiment.default_config(0.06)
    written = config.read_config(tmp_path / "stiff" / "controller.toml")
    assert (written.kd, written.posture_kp) == (6.0, 150.0) != (base.kd, base.posture_kp)
    assert (written.kp, written.delay, written.com_follow_time) == (
        base.kp,
        base.delay,
        base.com_follow_time,
    )
    assert config.read_config(tmp_path / "default" / "controller.toml") == base
    a, b = (pd.read_csv(tmp_path / d / "robustness.csv", index_col=0) for d in ("default", "stiff"))
    assert a.completed.all() and b.completed.all()
    assert (abs(a.max_com_excursion_m - b.max_com_excursion_m) > 1e-6).all()
    toml.write_text("[controller]\nkd = 6.0\nstifness = 1.0\n", encoding="utf-8")
    assert cli.main([*argv, "--out", str(tmp_path / "bad"), "--config", str(toml)]) == 2
    err = capsys.readouterr().err
    assert f"{toml}, line 3: unknown key 'stifness'" in err
    assert not (tmp_path / "bad").exists()
