"""The balance controller's configuration as a TOML file.

A file holds one ``[controller]`` table whose keys are the fields of
:class:`neuromech.balance.BalanceConfig` (SI units; see its documentation). Keys left out keep
the values of the configuration the file is read over (``base``; by default the experiment's,
:data:`neuromech.experiment.EXPERIMENT_CONFIG`), so a file may set only what it changes::

    [controller]
    kp = 12.0                             # 1/s^2, the three tasks' PID
    delay = 0.08                          # s
    priority = ["swing_foot", "com", "torso"]   # or their indices, [1, 0, 2]

:func:`write_config` writes every field with its units (``neuromech demo --write-config FILE``);
:func:`read_config` reads one (``neuromech demo --config FILE``). Every error names the file and,
where the key is written in it, the line, with what was expected.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import sys
import typing
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.9 and 3.10: the same parser from PyPI (a dependency there)
    import tomli as tomllib

from . import balance

__all__ = ["SECTION", "UNITS", "config_to_toml", "read_config", "write_config"]

#: The TOML table the controller's keys are in.
SECTION = "controller"

#: Units (and a short meaning) of each field, written as comments by :func:`write_config`.
UNITS: dict[str, str] = {
    "kp": "1/s^2, task PID proportional gain (the same for the three tasks)",
    "ki": "1/s^3, task PID integral gain",
    "kd": "1/s, task PID derivative gain",
    "integral_limit": "m s, bound on each integral",
    "delay": "s, neural delay of the task accelerations",
    "control_rate": "Hz",
    "priority": "task order, highest first: com, swing_foot, torso (or their indices 0, 1, 2)",
    "swing_body": "body of the swing-foot task",
    "swing_station": "m, task point in that body's frame",
    "torso_body": "body of the torso task",
    "torso_station": "m, task point in that body's frame",
    "posture_kp": "1/s^2, joint posture PD below the tasks",
    "posture_kd": "1/s",
    "torque_limit": "N m, bound on each joint torque",
    "com_follows_support": "true: the CoM target follows the support",
    "com_follow_time": "s, time constant of that follower (0: at once)",
    "capture_point_gain": "1, > 0: horizontal CoM by the capture-point law of this gain (0: PID)",
    "capture_point_cop_margin": "m, that law's CoP kept this far inside the support points at the "
    "heel",
    "capture_point_toe_margin": "m, the same at the toes",
    "capture_point_toe_margin_auto": "true: the toe margin from the translation's ideal ankle "
    "strategy (balance.scheduled_toe_margin) instead",
    "capture_point_lateral_margin": "m, the same on both sides across the foot",
    "capture_point_lateral": "true: the capture-point law also along ground z",
    "support_limits": "true: unilateral friction limits on the support points' forces",
    "support_friction": "1, pyramid friction coefficient of the support points",
    "support_min_load": "N, least normal force of each support point under the limits",
    "support_damping": "1/s, damping of the support foot's rotation about ground x, y, z in the "
    "support-consistent constraint (0: its spheres held at their velocity)",
    "support_limit_weights": "weights of the task errors the limits trade: priority ranks "
    "highest first [1/(m/s^2)^2], then the posture task [1/(rad/s^2)^2]",
}

_FIELDS = {f.name: f for f in dataclasses.fields(balance.BalanceConfig)}
_HINTS = typing.get_type_hints(balance.BalanceConfig)
_NONNEGATIVE = (
    "kp",
    "ki",
    "kd",
    "integral_limit",
    "delay",
    "posture_kp",
    "posture_kd",
    "com_follow_time",
    "capture_point_gain",
    "capture_point_cop_margin",
    "capture_point_toe_margin",
    "capture_point_lateral_margin",
    "support_min_load",
)
_POSITIVE = ("control_rate", "torque_limit", "support_friction")


def _line_of(text: str, key: str) -> int | None:
    """1-based line where ``key = ...`` or the table ``[key]`` is written (None if not found)."""
    k = re.escape(key)
    pattern = re.compile(rf"^\s*(?:(?:{k}|\"{k}\")\s*=|\[\s*{k}\s*\])")
    for i, line in enumerate(text.splitlines(), 1):
        if pattern.match(line):
            return i
    return None


def _where(path: str, text: str, key: str) -> str:
    line = _line_of(text, key)
    return f"{path}, line {line}" if line else path


def _convert(name: str, value, where: str):
    """The field's value from a TOML value, or ValueError naming what was expected."""
    hint = _HINTS[name]

    def bad(expected: str):
        return ValueError(f"{where}: '{name}' must be {expected}, got {value!r}")

    if hint is bool:
        if not isinstance(value, bool):
            raise bad("true or false")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad("a number")
        v = float(value)
        if not math.isfinite(v):
            raise bad("a finite number")
        if name in _NONNEGATIVE and v < 0:
            raise bad("a number >= 0")
        if name in _POSITIVE and not v > 0:
            raise bad("a number > 0")
        return v
    if hint is str:
        if not isinstance(value, str) or not value:
            raise bad("a non-empty string")
        return value
    if name == "priority":
        # Task names or their indices (BalanceController's), stored as names.
        tasks = balance.TASKS
        names = value
        if isinstance(value, list):
            names = [
                tasks[v]
                if isinstance(v, int) and not isinstance(v, bool) and 0 <= v < len(tasks)
                else v
                for v in value
            ]
        if (
            not isinstance(names, list)
            or len(names) != len(tasks)
            or not all(isinstance(n, str) for n in names)
            or sorted(names) != sorted(tasks)
        ):
            raise bad(
                f"a list of the tasks {list(tasks)} (names, or indices 0-{len(tasks) - 1}) in "
                "some order"
            )
        return tuple(names)

    def numbers(n: int, minimum: float, expected: str) -> tuple[float, ...]:
        # A list of n finite numbers >= minimum (booleans refused), as floats.
        if (
            not isinstance(value, list)
            or len(value) != n
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            or not all(math.isfinite(float(v)) and float(v) >= minimum for v in value)
        ):
            raise bad(expected)
        return tuple(float(v) for v in value)

    if name.endswith("_station"):
        return numbers(3, -math.inf, "a list of 3 numbers [m]")
    if name == "support_damping":
        return numbers(3, 0.0, "a list of 3 numbers >= 0 [1/s] (about ground x, y, z)")
    if name == "support_limit_weights":
        return numbers(
            4, 0.0, "a list of 4 numbers >= 0 (the priority ranks, then the posture task)"
        )
    raise AssertionError(f"no TOML conversion for field {name} ({hint})")  # a new field


def read_config(
    path: str | os.PathLike, base: balance.BalanceConfig | None = None
) -> balance.BalanceConfig:
    """The :class:`~neuromech.balance.BalanceConfig` of a TOML file's ``[controller]`` table over
    ``base`` (default :data:`neuromech.experiment.EXPERIMENT_CONFIG`). Raises FileNotFoundError
    for a missing file and ValueError (file, line, key, what was expected) for bad TOML, another
    table, an unknown key or a bad value."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"configuration file not found: {p}")
    text = p.read_text(encoding="utf-8")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{p}: not valid TOML: {e}") from None
    if base is None:
        from .experiment import EXPERIMENT_CONFIG

        base = EXPERIMENT_CONFIG
    other = [k for k in doc if k != SECTION]
    if other:
        raise ValueError(
            f"{_where(str(p), text, other[0])}: unknown key or table '{other[0]}'; "
            f"the file holds one [{SECTION}] table"
        )
    table = doc.get(SECTION, {})
    if not isinstance(table, dict):
        raise ValueError(f"{p}: '{SECTION}' must be a table ([{SECTION}])")
    changes = {}
    for key, value in table.items():
        where = _where(str(p), text, key)
        if key not in _FIELDS:
            raise ValueError(
                f"{where}: unknown key '{key}' in [{SECTION}]; known keys: {', '.join(_FIELDS)}"
            )
        changes[key] = _convert(key, value, where)
    return dataclasses.replace(base, **changes)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)  # shortest round-trip form
    if isinstance(v, int):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def config_to_toml(cfg: balance.BalanceConfig, header: str = "") -> str:
    """The TOML text of every field of ``cfg`` (exact: floats in their shortest round-trip
    form), with the units as comments; ``header``: comment lines at the top."""
    lines = [f"# {h}" for h in header.splitlines()] if header else []
    lines.append(f"[{SECTION}]")
    for name in _FIELDS:
        lines.append(f"{name} = {_toml_value(getattr(cfg, name))}  # {UNITS.get(name, '')}")
    return "\n".join(lines) + "\n"


def write_config(cfg: balance.BalanceConfig, path: str | os.PathLike, header: str = "") -> Path:
    """Writes :func:`config_to_toml` of ``cfg`` to ``path`` (folders created); returns it."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(config_to_toml(cfg, header), encoding="utf-8")
    return p
