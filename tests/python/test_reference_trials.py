"""Reference trials (issue 8 item 2): a randomized-gain balance run written as .trc / .mot and
read back through the same readers a user's real trial goes through."""

from __future__ import annotations

import numpy as np
import pytest

import neuromech as nm
from neuromech import balance, reference_trials
from neuromech.surrogate import fit_surrogate, trial_table


def test_trial_round_trips_and_fits(tmp_path) -> None:
    tr = reference_trials.generate_trial(
        tmp_path, "s1_ant_01", translation=0.06, seed=4, onset_range=(0.2, 0.4), after=0.5
    )
    assert tr.status == "completed"
    assert 0.2 <= tr.onset <= 0.4
    base = balance.BalanceConfig()
    assert tr.gains != (base.kp, base.ki, base.kd)
    model = balance.single_leg_setup(balance.SUBJECT_1).model
    q = reference_trials.read_trial(model, tr.kinematics)
    assert len(q) == pytest.approx((tr.onset + 0.5) * 100 + 1, abs=1)
    # Markers in the .trc are the model's markers at the .mot's coordinates (file precision).
    markers = nm.io.read_trc(tr.trc)
    k = len(q) // 2
    want = np.asarray(model.marker_positions(q.iloc[k].to_numpy()))
    got = markers.iloc[k].to_numpy().reshape(-1, 3)
    np.testing.assert_allclose(got, want, atol=1e-4)
    # Ground reactions: the right foot carries the weight, the left none.
    grf = nm.io.read_storage(tr.grf)
    weight = model.total_mass * 9.80665
    late = grf[grf.index > tr.onset]
    np.testing.assert_allclose(late.ground_force_r_vy.mean(), weight, rtol=0.05)
    assert late.ground_force_l_vy.abs().max() == 0.0
    # The trial feeds the surrogate fit of eq. 1.
    table = trial_table(model, q, swing_foot=("calcn_l", np.zeros(3)))
    s = fit_surrogate(table)
    assert s.n_samples == len(q) and np.all(np.isfinite(s.coefficients))
    print(s.report())
