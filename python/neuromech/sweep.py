"""Parameter sweeps: one function over many cases, serially, on a local process pool, or on a Dask
cluster (``dask.distributed``), with progress lines and partial results on failure.

A case is a mapping of keyword arguments; the function is called as ``fn(**case)`` and returns a
mapping of scalar outputs (numbers, strings, booleans). :func:`run_sweep` returns one row per case
(its arguments, ``status``, ``error``, ``wall_s`` and the outputs) in the cases' order, whatever
order they finish in::

    from neuromech import sweep
    cases = sweep.one_at_a_time({"masses": [-0.3, 0.3], "lengths": [-0.1, 0.1]})
    table = sweep.run_sweep(my_case, cases, executor="process", max_workers=2, out="sweep.csv")

``executor``: ``"serial"`` (in this process), ``"process"`` (a local pool of ``max_workers``
processes, started by *spawn*: the function must be importable, i.e. defined at the top level of a
module, and a script that starts a sweep must do so under ``if __name__ == "__main__":``, as
:mod:`multiprocessing` requires), a :class:`concurrent.futures.Executor`, a
``dask.distributed.Client``, or a scheduler address such as ``"tcp://10.0.0.5:8786"`` (a Client is
made for it; the ``common`` arguments are scattered to the workers once). A case that raises does
not stop the others: its row says ``failed`` with the exception. With ``out``, the table is
rewritten as CSV after every finished case, so an interrupted or crashed sweep leaves what it
finished.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import math
import multiprocessing
import os
import pickle
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

__all__ = ["full_factorial", "one_at_a_time", "run_sweep"]

#: Columns every sweep table has, after the cases' arguments and before the outputs: the case's
#: identity (``case_id``, a hash of its arguments, by which ``resume`` recognises it), how it
#: ended, the exception of a failed case, and its wall time [s].
STATUS_COLUMNS = ("case_id", "status", "error", "wall_s")


def case_id(case: Mapping[str, Any], common: Mapping[str, Any] | None = None) -> str:
    """A short, stable identity of a case's arguments and the sweep's shared ones, the
    ``case_id`` column: SHA-1 of the case's sorted reprs (floats by their shortest round-trip
    repr) and of the pickled ``common`` (so a sweep resumed with other shared arguments, e.g.
    another fitted surrogate, reuses nothing)."""
    h = hashlib.sha1(repr(sorted((str(k), repr(v)) for k, v in case.items())).encode("utf-8"))
    if common:
        h.update(pickle.dumps(sorted(common.items(), key=lambda kv: kv[0]), protocol=4))
    return h.hexdigest()[:16]


def one_at_a_time(
    levels: Mapping[str, Sequence[Any]], base: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """Cases that vary one parameter at a time: for each name and each of its levels, ``base``
    with ``parameter = name`` and ``level = value`` (so a function of ``(parameter, level, **base)``
    handles every name). ValueError for a name without levels."""
    cases = []
    for name, values in levels.items():
        values = list(values)
        if not values:
            raise ValueError(f"one_at_a_time: parameter {name!r} has no levels")
        for v in values:
            cases.append({**(base or {}), "parameter": name, "level": v})
    return cases


def full_factorial(
    levels: Mapping[str, Sequence[Any]], base: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """Every combination of the parameters' levels (the last name varies fastest), each case
    ``base`` with one value per name. ValueError for a name without levels."""
    names = list(levels)
    values = [list(levels[n]) for n in names]
    for n, v in zip(names, values):
        if not v:
            raise ValueError(f"full_factorial: parameter {n!r} has no levels")
    return [{**(base or {}), **dict(zip(names, combo))} for combo in itertools.product(*values)]


def _call(
    fn: Callable[..., Mapping[str, Any]], case: Mapping[str, Any], common: Mapping[str, Any]
) -> dict[str, Any]:
    """Runs one case: its outputs with status "ok", or status "failed" and the exception."""
    t0 = time.perf_counter()
    try:
        outputs = fn(**case, **common)
        if not isinstance(outputs, Mapping):
            raise TypeError(f"the case function returned {type(outputs).__name__}, not a mapping")
        row = {"status": "ok", "error": "", **dict(outputs)}
    except Exception as e:  # a failed case is a result, not the end of the sweep
        row = {"status": "failed", "error": f"{type(e).__name__}: {e}"}
    row["wall_s"] = time.perf_counter() - t0
    return row


def _result(future: Any) -> dict[str, Any]:
    """A finished future's row; a worker that died (a crash in compiled code, a kill) fails its
    case instead of the sweep."""
    try:
        return future.result()
    except Exception as e:
        return {
            "status": "failed",
            "error": f"worker lost: {type(e).__name__}: {e}",
            "wall_s": math.nan,
        }


def _earlier_rows(
    path: Path, cases: Sequence[Mapping[str, Any]], ids: Sequence[str]
) -> dict[int, dict[str, Any]]:
    """The rows of an earlier run's CSV that finished "ok", by the position of the case with the
    same ``case_id`` (none if the file is absent); ValueError for a file that is no sweep table."""
    if not path.exists():
        return {}
    old = pd.read_csv(path, keep_default_na=False, na_values=[""])
    missing = [c for c in ("case_id", "status") if c not in old.columns]
    if missing:
        raise ValueError(f"{path}: not a sweep table (no column {missing[0]!r}), cannot resume")
    position = {cid: i for i, cid in enumerate(ids)}
    keys = {k for c in cases for k in c}
    done = {}
    for _, r in old[old.status == "ok"].iterrows():
        i = position.get(r["case_id"])
        if i is not None:
            row = {k: v for k, v in r.items() if k not in keys and k != "case"}
            row["error"] = ""
            done[i] = {
                k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()
            }
    return done


def _is_dask_client(obj: Any) -> bool:
    """Whether obj is a dask.distributed Client (without importing dask when it is not there)."""
    try:
        from distributed import Client
    except ImportError:
        return False
    return isinstance(obj, Client)


def _table(
    cases: Sequence[Mapping[str, Any]], rows: dict[int, dict[str, Any]], ids: Sequence[str]
) -> pd.DataFrame:
    """The finished cases in case order: their arguments, the status columns, the outputs."""
    keys: list[str] = []
    for c in cases:
        keys += [k for k in c if k not in keys]
    outs: list[str] = []
    for i in sorted(rows):
        outs += [k for k in rows[i] if k not in STATUS_COLUMNS and k not in outs]
    recs = []
    for i in sorted(rows):
        r = {k: cases[i].get(k) for k in keys}
        r.update({k: rows[i].get(k) for k in STATUS_COLUMNS})
        r["case_id"] = ids[i]
        r.update({k: rows[i].get(k) for k in outs})
        recs.append(r)
    df = pd.DataFrame.from_records(recs, index=pd.Index(sorted(rows), name="case"))
    return df.reindex(columns=[*keys, *STATUS_COLUMNS, *outs])


def run_sweep(
    fn: Callable[..., Mapping[str, Any]],
    cases: Iterable[Mapping[str, Any]],
    *,
    common: Mapping[str, Any] | None = None,
    executor: Any = "process",
    max_workers: int | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    progress: Callable[[str], None] | None = print,
    describe: Callable[[Mapping[str, Any]], str] | None = None,
) -> pd.DataFrame:
    """Runs ``fn(**case)`` for every case and returns the table (one row per case, index
    ``case``: the case's position). See the module's docstring for ``executor``.

    Args:
        fn: the case function; returns a mapping of scalar outputs.
        cases: mappings of keyword arguments (picklable for processes and Dask).
        common: keyword arguments of every call that are not in the table (e.g. a fitted model
            shared by all cases); a name in both is a ValueError.
        max_workers: processes of ``executor="process"`` (default: ``os.cpu_count()``).
        out: CSV path rewritten after every finished case (partial results), or None.
        resume: with ``out``, the cases whose ``case_id`` (arguments and ``common``) the
            existing file holds with status "ok" are taken from it (outputs as read back from the
            CSV) and not run again; the failed and missing ones run.
        progress: called with one line per finished case (``None``: silent).
        describe: a case's label in the progress lines (default: its ``key=value`` pairs).

    Raises:
        ValueError: no cases, a non-mapping case, an unknown executor name, bad ``max_workers``.
    """
    cases = list(cases)
    bad = [i for i, c in enumerate(cases) if not isinstance(c, Mapping)]
    if bad:
        raise ValueError(f"run_sweep: cases {bad} are not mappings of keyword arguments")
    cases = [dict(c) for c in cases]
    if not cases:
        raise ValueError("run_sweep: no cases")
    common = dict(common or {})
    both = sorted({k for c in cases for k in c} & set(common))
    if both:
        raise ValueError(f"run_sweep: {both} are both in the cases and in common")
    if max_workers is not None and not (isinstance(max_workers, int) and max_workers >= 1):
        raise ValueError(f"run_sweep: max_workers must be an integer >= 1, got {max_workers!r}")
    label = describe or (lambda c: ", ".join(f"{k}={v}" for k, v in c.items()))
    ids = [case_id(c, common) for c in cases]
    rows: dict[int, dict[str, Any]] = {}
    path = Path(out) if out is not None else None
    if resume:
        if path is None:
            raise ValueError("run_sweep: resume needs out, the CSV of the earlier run")
        rows.update(_earlier_rows(path, cases, ids))
        if progress is not None and rows:
            progress(f"resumed {len(rows)} of {len(cases)} cases from {path}")
    todo = [i for i in range(len(cases)) if i not in rows]
    t_start = time.perf_counter()
    width = len(str(len(cases)))

    def finished(i: int, row: dict[str, Any]) -> None:
        rows[i] = row
        if path is not None:
            _table(cases, rows, ids).to_csv(path, float_format="%.17g")
        if progress is not None:
            what = "ok" if row["status"] == "ok" else row["error"]
            took = f" in {row['wall_s']:.1f} s" if math.isfinite(row["wall_s"]) else ""
            progress(
                f"[{time.perf_counter() - t_start:7.1f} s] case {len(rows):>{width}}/{len(cases)} "
                f"({label(cases[i])}): {what}{took}"
            )

    owned = None
    try:
        if not todo:
            pass
        elif executor == "serial":
            for i in todo:
                finished(i, _call(fn, cases[i], common))
        else:
            if isinstance(executor, str) and executor != "process":
                if "://" not in executor:
                    raise ValueError(
                        "run_sweep: executor must be 'serial', 'process', a "
                        "concurrent.futures.Executor, a dask.distributed.Client or a scheduler "
                        f"address like 'tcp://host:8786'; got {executor!r}"
                    )
                from distributed import Client  # the optional dask extra

                executor = owned = Client(executor)
            if executor == "process":
                n = max_workers or os.cpu_count() or 1
                executor = owned = cf.ProcessPoolExecutor(
                    max_workers=min(n, len(todo)), mp_context=multiprocessing.get_context("spawn")
                )
            if _is_dask_client(executor):
                from distributed import as_completed

                # The shared arguments go to the workers once, not with every case.
                shared = executor.scatter(common, broadcast=True) if common else common
                futures = {
                    executor.submit(_call, fn, cases[i], shared, pure=False): i for i in todo
                }
                for f in as_completed(futures):
                    finished(futures[f], _result(f))
            elif isinstance(executor, cf.Executor):
                futures = {executor.submit(_call, fn, cases[i], common): i for i in todo}
                for f in cf.as_completed(futures):
                    finished(futures[f], _result(f))
            else:
                raise ValueError(
                    f"run_sweep: executor {type(executor).__name__} is neither a "
                    "concurrent.futures.Executor nor a dask.distributed.Client"
                )
    finally:
        if owned is not None:
            if isinstance(owned, cf.Executor):
                owned.shutdown(wait=False, cancel_futures=True)
            else:
                owned.close()
    return _table(cases, rows, ids)
