"""Core numerics against SciPy: the natural cubic spline used to sample measured data."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from neuromech import _core


def test_natural_cubic_spline_matches_scipy() -> None:
    rng = np.random.default_rng(4)
    x = np.cumsum(rng.uniform(0.05, 0.3, 25))
    y = rng.standard_normal((25, 3))
    ours = _core.NaturalCubicSpline(x, y)
    ref = CubicSpline(x, y, bc_type="natural")
    for xi in np.linspace(x[0], x[-1], 97):
        for order in (0, 1, 2):
            np.testing.assert_allclose(ours(xi, order), ref(xi, order), rtol=1e-10, atol=1e-10)
    # Linear continuation outside the samples.
    slope = ref(x[-1], 1)
    np.testing.assert_allclose(ours(x[-1] + 0.5, 0), y[-1] + 0.5 * slope, rtol=1e-10)


def test_natural_cubic_spline_errors() -> None:
    with pytest.raises(ValueError, match="increase strictly"):
        _core.NaturalCubicSpline(np.array([0.0, 1.0, 1.0]), np.zeros((3, 1)))
    with pytest.raises(ValueError, match="at least 2 samples"):
        _core.NaturalCubicSpline(np.array([0.0]), np.zeros((1, 1)))
