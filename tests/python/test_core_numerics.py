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


def test_expression_evaluates_lepton_syntax_and_names_errors() -> None:
    """_core.Expression (the ExpressionBasedCoordinateForce parser): values against NumPy, the
    precedence OpenSim's Lepton uses (checked there in test_inverse_dynamics_opensim.py), and
    ValueErrors naming the character."""
    e = _core.Expression("-q^2*5 + 2^2^q - min(qdot, 0.5) + sqrt(abs(qdot))", ["q", "qdot"])
    q, v = 0.3, -0.2
    assert e([q, v]) == pytest.approx(-(q**2) * 5 + 2 ** (2**q) - min(v, 0.5) + np.sqrt(abs(v)))
    assert e.text.startswith("-q^2") and e.variables == ["q", "qdot"]
    with pytest.raises(
        ValueError, match=r"expression '2\*k': unknown variable 'k' .* at character 3"
    ):
        _core.Expression("2*k", ["q", "qdot"])
    with pytest.raises(ValueError, match="unknown function 'floor'"):
        _core.Expression("floor(q)", ["q"])
    with pytest.raises(ValueError, match="expression values"):
        e([1.0])
