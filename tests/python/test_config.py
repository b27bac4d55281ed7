"""The controller's TOML configuration: exact round trip, partial files over a base, errors that
name the file, line and key, and the command line's --config / --write-config."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import pytest

from neuromech import balance, cli, config, experiment


def test_round_trip_is_exact(tmp_path: Path) -> None:
    # Every field, with floats that have no short decimal form.
    cfg = dataclasses.replace(
        experiment.EXPERIMENT_CONFIG,
        kp=0.1 + 0.2,
        delay=1.0 / 17.0,
        priority=("torso", "com", "swing_foot"),
        swing_station=(1e-17, -0.0, 2.0 / 3.0),
        com_follows_support=False,
        torso_body="torso",
        capture_point_gain=1.0 / 3.0,
        support_limits=True,
        support_min_load=0.1 + 0.7,
        support_damping=(5.0 / 3.0, 0.0, 1e-3),
        support_limit_weights=(1e3, 1.0 / 3.0, 0.0, 1e-2),
    )
    path = config.write_config(cfg, tmp_path / "sub" / "c.toml", header="a\nb")
    text = path.read_text()
    assert text.startswith("# a\n# b\n[controller]\n")
    back = config.read_config(path, base=balance.BalanceConfig())
    assert back == cfg
    # Each field is written once, with its units as a comment.
    doc = config.tomllib.loads(text)
    assert set(doc["controller"]) == {f.name for f in dataclasses.fields(balance.BalanceConfig)}
    assert "kp = 0.30000000000000004  # 1/s^2" in text
    assert set(config.UNITS) == set(doc["controller"])


def test_partial_file_keeps_the_base(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text('[controller]\nkp = 12\npriority = ["swing_foot", "com", "torso"]\n')
    got = config.read_config(path)  # over the experiment's configuration
    want = dataclasses.replace(
        experiment.EXPERIMENT_CONFIG, kp=12.0, priority=("swing_foot", "com", "torso")
    )
    assert got == want and isinstance(got.kp, float)
    assert got.priority_indices() == [1, 0, 2]
    # The tasks' indices (as BalanceConfig and BalanceController take them) mean the same, and
    # are stored as names.
    path.write_text("[controller]\nkp = 12\npriority = [1, 0, 2]\n")
    assert config.read_config(path) == want
    path.write_text('[controller]\npriority = [2, "com", 1]\n')
    assert config.read_config(path).priority == ("torso", "com", "swing_foot")
    # An empty file (or an empty table) is the base itself.
    path.write_text("# nothing\n")
    assert config.read_config(path, base=balance.BalanceConfig()) == balance.BalanceConfig()


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("[controller]\n\nkpp = 1.0\n", r"c\.toml, line 3: unknown key 'kpp' in \[controller\]"),
        ("[controller]\nkp = true\n", r"line 2: 'kp' must be a number, got True"),
        ('[controller]\ndelay = "60 ms"\n', r"line 2: 'delay' must be a number, got '60 ms'"),
        ("[controller]\ndelay = -0.06\n", r"'delay' must be a number >= 0, got -0.06"),
        ("[controller]\ncontrol_rate = 0\n", r"'control_rate' must be a number > 0, got 0"),
        ("[controller]\ndelay = nan\n", r"'delay' must be a finite number"),
        ("[controller]\ncom_follows_support = 1\n", r"'com_follows_support' must be true or"),
        ('[controller]\npriority = ["com", "torso"]\n', r"'priority' must be a list of the tasks"),
        ('[controller]\npriority = ["com", "com", "torso"]\n', r"'priority' must be a list"),
        ("[controller]\npriority = [0, 1, 3]\n", r"names, or indices 0-2\) in some order, got"),
        ("[controller]\npriority = [0, 1, true]\n", r"'priority' must be a list of the tasks"),
        ("[controller]\npriority = [0, 1, 1.0]\n", r"'priority' must be a list of the tasks"),
        ("[controller]\ntorso_station = [0, 0.3]\n", r"'torso_station' must be a list of 3"),
        ('[controller]\nswing_body = ""\n', r"'swing_body' must be a non-empty string"),
        ("[controller]\nkp = \n", r"c\.toml: not valid TOML: .*line 2"),
        ("[experiment]\nseed = 1\n", r"c\.toml, line 1: unknown key or table 'experiment'"),
        ("controller = 3\n", r"'controller' must be a table"),
        ("[controller]\nsupport_friction = 0\n", r"'support_friction' must be a number > 0"),
        ("[controller]\nsupport_min_load = -5\n", r"'support_min_load' must be a number >= 0"),
        (
            "[controller]\nsupport_damping = 5\n",
            r"'support_damping' must be a list of 3 numbers >= 0",
        ),
        ("[controller]\nsupport_damping = [5, -1, 0]\n", r"'support_damping' must be a list of 3"),
        ("[controller]\ncapture_point_gain = -1\n", r"'capture_point_gain' must be a number >="),
        ("[controller]\nsupport_limits = 1\n", r"'support_limits' must be true or false"),
        ("[controller]\nsupport_limit_weights = [1, 2, 3]\n", r"a list of 4 numbers >= 0"),
        ("[controller]\nsupport_limit_weights = [1, 2, 3, -4]\n", r"a list of 4 numbers >= 0"),
    ],
)
def test_errors_name_file_line_and_key(tmp_path: Path, body: str, message: str) -> None:
    path = tmp_path / "c.toml"
    path.write_text(body)
    with pytest.raises(ValueError, match=message):
        config.read_config(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="configuration file not found: .*none.toml"):
        config.read_config(tmp_path / "none.toml")


def test_command_line_writes_and_reads_the_configuration(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "c.toml"
    assert cli.main(["demo", "--write-config", str(path)]) == 0
    assert config.read_config(path, base=balance.BalanceConfig()) == experiment.EXPERIMENT_CONFIG
    # --config reaches the experiment: the edited file's values, the rest unchanged.
    path.write_text(path.read_text().replace("kd = 4.0", "kd = 5.5"))
    seen = {}

    def fake(out_dir, **kwargs):
        seen.update(kwargs)
        return SimpleNamespace(tables={}, figures={}, timings={"total": 0.0}, ok=True)

    monkeypatch.setattr(experiment, "run_balance_experiment", fake)
    assert cli.main(["demo", "--config", str(path), "--out", str(tmp_path / "out")]) == 0
    assert seen["config"] == dataclasses.replace(experiment.EXPERIMENT_CONFIG, kd=5.5)
    # A bad file: exit status 2 and the reason, nothing run.
    seen.clear()
    path.write_text("[controller]\nkd = -1\n")
    assert cli.main(["demo", "--config", str(path)]) == 2
    assert "line 2: 'kd' must be a number >= 0, got -1" in capsys.readouterr().err
    assert not seen
    # Beyond 6 cm the base is LARGE_TRANSLATION_CONFIG: --write-config writes it, and a partial
    # --config file edits it.
    big = tmp_path / "big.toml"
    assert cli.main(["demo", "--translation", "0.12", "--write-config", str(big)]) == 0
    assert config.read_config(big) == experiment.LARGE_TRANSLATION_CONFIG
    big.write_text("[controller]\ncapture_point_gain = 2.0\n")
    argv = ["demo", "--translation", "0.12", "--config", str(big), "--out", str(tmp_path / "o")]
    assert cli.main(argv) == 0
    assert seen["config"] == dataclasses.replace(
        experiment.LARGE_TRANSLATION_CONFIG, capture_point_gain=2.0
    )
    # --strength and --subject reach the experiment's Subject (default: Delp's forces).
    assert seen["subject"] == balance.SUBJECT_1 and seen["subject"].strength == "delp1990"
    argv = ["demo", "--subject", "2", "--strength", "handsfield2014", "--out", str(tmp_path / "s")]
    assert cli.main(argv) == 0
    assert seen["subject"] == dataclasses.replace(balance.SUBJECT_2, strength="handsfield2014")


def test_a_body_the_model_lacks_stops_the_experiment_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "c.toml"
    path.write_text('[controller]\nswing_body = "calcn_x"\n')
    out = tmp_path / "out"
    assert cli.main(["demo", "--config", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "config.swing_body = 'calcn_x' is not a body of the model; bodies: ground, pelvis" in err
    assert not (out / "trials").exists()
