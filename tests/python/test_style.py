"""The house style is checked, not hoped for: ruff (lint and format) on the Python tree and
clang-format (the version pinned in pyproject.toml's ``dev`` extra and scripts/setup-env.sh) on the
C++ tree. A failure lists the files to reformat and the command that does it."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PY_DIRS = ["python", "tests", "scripts", "bench"]
CPP_DIRS = ["cpp", "tests/cpp"]
CPP_SUFFIXES = {".cpp", ".hpp", ".h"}


def _pinned_clang_format() -> str:
    """The clang-format version pinned in pyproject.toml (dev extra: clang-format==X.Y.Z)."""
    m = re.search(r'"clang-format==([0-9.]+)"', (ROOT / "pyproject.toml").read_text())
    assert m, "pyproject.toml's dev extra must pin clang-format==X.Y.Z"
    return m.group(1)


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


def _clang_format() -> str:
    """The clang-format executable of this environment (the PyPI wheel's, next to python)."""
    exe = Path(sys.executable).with_name("clang-format")
    found = str(exe) if exe.exists() else shutil.which("clang-format")
    pin = _pinned_clang_format()
    assert found, f"clang-format is not installed: pip install clang-format=={pin}"
    version = _run([found, "--version"]).stdout
    assert f"version {pin}" in version, (
        f"{found} is {version.strip()!r}; the tree is formatted with {pin}: "
        f"pip install clang-format=={pin}"
    )
    return found


def test_python_sources_pass_ruff_lint_and_format() -> None:
    dirs = [d for d in PY_DIRS if (ROOT / d).is_dir()]
    lint = _run([sys.executable, "-m", "ruff", "check", *dirs])
    assert lint.returncode == 0, f"ruff check failed:\n{lint.stdout}{lint.stderr}"
    fmt = _run([sys.executable, "-m", "ruff", "format", "--check", *dirs])
    assert fmt.returncode == 0, (
        f"not ruff-formatted (run: ruff format {' '.join(dirs)}):\n{fmt.stdout}{fmt.stderr}"
    )


def test_cpp_sources_are_clang_formatted() -> None:
    exe = _clang_format()
    files = sorted(
        str(p.relative_to(ROOT))
        for d in CPP_DIRS
        for p in (ROOT / d).rglob("*")
        if p.suffix in CPP_SUFFIXES and p.is_file()
    )
    assert len(files) > 100, f"expected the C++ tree under {CPP_DIRS}, found {len(files)} files"
    bad = []
    for k in range(0, len(files), 50):
        r = _run([exe, "--dry-run", "--Werror", *files[k : k + 50]])
        bad += sorted(set(re.findall(r"^(\S+?):\d+:\d+: error", r.stderr, flags=re.M)))
        assert r.returncode == 0 or bad, f"clang-format failed:\n{r.stderr[:2000]}"
    assert not bad, f"{len(bad)} C++ files not clang-formatted (run: clang-format -i FILE):\n" + (
        "\n".join(bad)
    )


def test_the_cpp_check_would_catch_an_unformatted_file(tmp_path: Path) -> None:
    """The check is not vacuous: clang-format flags a badly formatted file with the repo's style."""
    f = tmp_path / "bad.cpp"
    f.write_text("int  x=1;\n")
    shutil.copy(ROOT / ".clang-format", tmp_path / ".clang-format")
    r = _run([_clang_format(), "--dry-run", "--Werror", str(f)])
    assert r.returncode != 0 and "bad.cpp" in r.stderr


def test_the_clang_format_pin_is_the_same_everywhere() -> None:
    """The version is written in three places (pyproject's test and dev extras, the set-up
    script); they must agree, or CI and developers would format differently."""
    pins = re.findall(r'"clang-format==([0-9.]+)"', (ROOT / "pyproject.toml").read_text())
    pins += re.findall(
        r'"clang-format==([0-9.]+)"', (ROOT / "scripts" / "setup-env.sh").read_text()
    )
    assert len(pins) == 3 and len(set(pins)) == 1, pins
