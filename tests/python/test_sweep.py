"""neuromech.sweep: the same table serially, on a spawned process pool and on a Dask cluster;
failed cases, dead workers and interruptions leave the other cases' results."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import sweep_cases as sc

from neuromech import sweep

LEVELS = {"masses": [-0.3, 0.2], "inertias": [0.5], "lengths": [-0.1]}


def test_case_grids() -> None:
    cases = sweep.one_at_a_time(LEVELS, base={"height": 1.72})
    assert cases == [
        {"height": 1.72, "parameter": "masses", "level": -0.3},
        {"height": 1.72, "parameter": "masses", "level": 0.2},
        {"height": 1.72, "parameter": "inertias", "level": 0.5},
        {"height": 1.72, "parameter": "lengths", "level": -0.1},
    ]
    grid = sweep.full_factorial({"a": [1, 2], "b": ["x", "y", "z"]}, base={"c": 0})
    assert len(grid) == 6 and grid[1] == {"c": 0, "a": 1, "b": "y"} and grid[3]["a"] == 2
    with pytest.raises(ValueError, match="parameter 'lengths' has no levels"):
        sweep.one_at_a_time({"lengths": []})
    with pytest.raises(ValueError, match="parameter 'b' has no levels"):
        sweep.full_factorial({"a": [1], "b": []})


@pytest.fixture(scope="module")
def serial() -> pd.DataFrame:
    lines: list[str] = []
    t = sweep.run_sweep(
        sc.varied_mass, sweep.one_at_a_time(LEVELS), executor="serial", progress=lines.append
    )
    assert len(lines) == 4 and lines[-1].split("] ")[1].startswith("case 4/4 (parameter=lengths")
    return t


def test_serial_sweep_against_the_variations(serial: pd.DataFrame) -> None:
    """Rows in case order with the arguments, status and outputs; the masses variation scales the
    total mass by 1 + level (issue 4's variation functions), the others keep it."""
    assert list(serial.columns[:6]) == [
        "parameter",
        "level",
        "case_id",
        "status",
        "error",
        "wall_s",
    ]
    assert serial.case_id[0] == sweep.case_id({"parameter": "masses", "level": -0.3})
    assert serial.case_id.nunique() == 4
    assert (serial.status == "ok").all() and (serial.error == "").all()
    want = 68.0 * np.array([0.7, 1.2, 1.0, 1.0])
    np.testing.assert_allclose(serial.total_mass, want, rtol=1e-12)
    assert (serial.nq == 23).all() and (serial.pid == os.getpid()).all()


def test_process_pool_gives_the_serial_table(serial: pd.DataFrame, tmp_path: Path) -> None:
    """Two spawned workers: the same outputs, computed in other processes; the CSV holds the
    table."""
    out = tmp_path / "sweep.csv"
    t = sweep.run_sweep(
        sc.varied_mass,
        sweep.one_at_a_time(LEVELS),
        common={"mass": 68.0},
        max_workers=2,
        out=out,
        progress=None,
    )
    cols = ["parameter", "level", "status", "total_mass", "nq"]
    pd.testing.assert_frame_equal(t[cols], serial[cols])
    assert os.getpid() not in set(t.pid) and 1 <= t.pid.nunique() <= 2
    back = pd.read_csv(out, index_col="case", keep_default_na=False)
    np.testing.assert_array_equal(back.total_mass.to_numpy(float), t.total_mass.to_numpy())


def test_dask_cluster_gives_the_serial_table(serial: pd.DataFrame) -> None:
    """A local Dask cluster of two worker processes, given as a Client and as its address."""
    if os.environ.get("CI"):  # CI installs the dask extra: there this test must run
        import distributed
    else:
        distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    cols = ["parameter", "level", "status", "total_mass", "nq"]
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        # With shared arguments (scattered to the workers once): the subject's size.
        t = sweep.run_sweep(
            sc.varied_mass,
            sweep.one_at_a_time(LEVELS),
            common={"height": 1.72, "mass": 68.0},
            executor=client,
        )
        pd.testing.assert_frame_equal(t[cols], serial[cols])
        assert "height" not in t.columns
        assert os.getpid() not in set(t.pid)
        t2 = sweep.run_sweep(
            sc.varied_mass,
            sweep.one_at_a_time({"masses": [0.1]}),
            executor=cluster.scheduler_address,
            progress=None,
        )
        assert t2.total_mass.iloc[0] == pytest.approx(68.0 * 1.1, rel=1e-12)


@pytest.mark.parametrize("executor", ["serial", "process"])
def test_a_failed_case_does_not_stop_the_others(executor: str, tmp_path: Path) -> None:
    lines: list[str] = []
    cases = [{"x": k} for k in range(4)]
    t = sweep.run_sweep(
        sc.square_unless_two, cases, executor=executor, max_workers=2, progress=lines.append
    )
    assert list(t.status) == ["ok", "ok", "failed", "ok"]
    assert t.error[2] == "ValueError: two is not allowed"
    assert list(t.y[[0, 1, 3]]) == [0, 1, 9] and np.isnan(t.y[2])
    assert any("(x=2): ValueError: two is not allowed in" in ln for ln in lines)
    bad = sweep.run_sweep(sc.not_a_mapping, [{"x": 1}], executor=executor, progress=None)
    assert bad.error[0] == "TypeError: the case function returned list, not a mapping"


def test_resume_runs_only_what_did_not_finish(tmp_path: Path) -> None:
    """An interrupted sweep resumed from its CSV: the finished cases come from the file, the
    rest run; a failed case runs again; a changed grid reuses only the cases it shares."""
    out = tmp_path / "sweep.csv"
    cases = [{"x": k} for k in range(6)]
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(sc.interrupted_at_three, cases, executor="serial", out=out, progress=None)
    lines: list[str] = []
    t = sweep.run_sweep(
        sc.square_unless_two, cases, executor="serial", out=out, resume=True, progress=lines.append
    )
    assert lines[0] == f"resumed 3 of 6 cases from {out}"
    assert [ln.split("(")[1].split(")")[0] for ln in lines[1:]] == ["x=3", "x=4", "x=5"]
    # x = 0, 1, 2 are interrupted_at_three's (y = x), the others square_unless_two's.
    assert list(t.y) == [0, 1, 2, 9, 16, 25] and (t.status == "ok").all()
    # A changed grid: x = 4, 5 come from the file, x = 2 (now failing) and 6 run.
    lines.clear()
    t = sweep.run_sweep(
        sc.square_unless_two,
        [{"x": 2}, {"x": 4}, {"x": 5}, {"x": 6}],
        executor="serial",
        out=out,
        resume=True,
        progress=lines.append,
    )
    assert lines[0] == f"resumed 3 of 4 cases from {out}"  # x = 2 was "ok" in the file
    assert list(t.y) == [2, 16, 25, 36] and len(lines) == 2
    # Other shared arguments: nothing is reused.
    lines.clear()
    sweep.run_sweep(
        sc.varied_mass,
        [{"parameter": "masses", "level": 0.1}],
        executor="serial",
        out=tmp_path / "m.csv",
        progress=None,
    )
    t = sweep.run_sweep(
        sc.varied_mass,
        [{"parameter": "masses", "level": 0.1}],
        common={"mass": 70.0},
        executor="serial",
        out=tmp_path / "m.csv",
        resume=True,
        progress=lines.append,
    )
    assert not lines[0].startswith("resumed") and t.total_mass[0] == pytest.approx(77.0)
    # Failed rows run again.
    bad = tmp_path / "bad.csv"
    sweep.run_sweep(sc.square_unless_two, [{"x": 2}], executor="serial", out=bad, progress=None)
    t = sweep.run_sweep(
        sc.interrupted_at_three, [{"x": 2}], executor="serial", out=bad, resume=True, progress=None
    )
    assert t.status[0] == "ok" and t.y[0] == 2
    with pytest.raises(ValueError, match="resume needs out"):
        sweep.run_sweep(sc.square_unless_two, cases, executor="serial", resume=True)
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a sweep table \\(no column 'case_id'\\)"):
        sweep.run_sweep(sc.square_unless_two, cases, out=other, resume=True, progress=None)


def test_an_interrupted_sweep_leaves_its_finished_cases(tmp_path: Path) -> None:
    out = tmp_path / "partial.csv"
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(
            sc.interrupted_at_three,
            [{"x": k} for k in range(6)],
            executor="serial",
            out=out,
            progress=None,
        )
    back = pd.read_csv(out, index_col="case")
    assert list(back.index) == [0, 1, 2] and list(back.y) == [0, 1, 2]


def test_a_dead_worker_fails_its_case_without_hanging() -> None:
    """A worker that exits (as a segfault in compiled code would) breaks the pool: its case and
    the ones still pending fail with the reason; the sweep returns."""
    t = sweep.run_sweep(sc.dies_at_one, [{"x": k} for k in range(3)], max_workers=1, progress=None)
    assert len(t) == 3 and t.status[1] == "failed"
    assert t.error[1].startswith("worker lost: BrokenProcessPool")
    assert set(t.status[t.status != "ok"].index) >= {1}


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="no cases"):
        sweep.run_sweep(sc.square_unless_two, [])
    with pytest.raises(ValueError, match=r"cases \[1\] are not mappings"):
        sweep.run_sweep(sc.square_unless_two, [{"x": 1}, 3])
    with pytest.raises(ValueError, match=r"\['x'\] are both in the cases and in common"):
        sweep.run_sweep(sc.square_unless_two, [{"x": 1}], common={"x": 2})
    with pytest.raises(ValueError, match="max_workers must be an integer >= 1, got 0"):
        sweep.run_sweep(sc.square_unless_two, [{"x": 1}], max_workers=0)
    with pytest.raises(ValueError, match="executor must be 'serial', 'process'"):
        sweep.run_sweep(sc.square_unless_two, [{"x": 1}], executor="threads")
    with pytest.raises(ValueError, match="executor int is neither"):
        sweep.run_sweep(sc.square_unless_two, [{"x": 1}], executor=3)
