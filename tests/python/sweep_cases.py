"""Case functions for tests/python/test_sweep.py, importable by spawned and Dask worker processes."""

from __future__ import annotations

import os


def varied_mass(parameter: str, level: float, height: float = 1.72, mass: float = 68.0) -> dict:
    """The default model's total mass under one variation, and the process that built it."""
    from neuromech import default_model as dm

    model = dm.build_model(height, mass, overrides={"variations": {parameter: level}})
    return {"total_mass": model.total_mass, "nq": model.nq, "pid": os.getpid()}


def square_unless_two(x: int) -> dict:
    """x^2, or a ValueError for x = 2."""
    if x == 2:
        raise ValueError("two is not allowed")
    return {"y": x * x}


def interrupted_at_three(x: int) -> dict:
    """x, or a KeyboardInterrupt (not an Exception: it stops the sweep) at x = 3."""
    if x == 3:
        raise KeyboardInterrupt
    return {"y": x}


def dies_at_one(x: int) -> dict:
    """The worker process exits without a word at x = 1 (as a crash in compiled code would)."""
    if x == 1:
        os._exit(3)
    return {"y": x}


def not_a_mapping(x: int) -> list:
    return [x]
