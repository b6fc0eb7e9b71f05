"""verify's one error budget (rotordrop/checks/budget.py) and the criteria of the statistical
checks that a bit-level change of the arithmetic must not cross (rotordrop/checks/adaptive_checks.py)."""

import random

import pytest
import scipy.stats

from rotordrop.checks.adaptive_checks import brackets_within_a_step, nearest_within_noise
from rotordrop.checks.budget import FAMILY_ALPHA, apply_budget, statistical_test
from rotordrop.checks.verification import Check
from rotordrop.studies.uncertainty import holm, holm_adjusted


def _step_down(pvalues, alpha):
    """Holm's procedure as Holm (1979) states it: sort, compare the k-th smallest with
    alpha / (m - k + 1), stop at the first that is not rejected."""
    m = len(pvalues)
    rejected = [False] * m
    for rank, i in enumerate(sorted(range(m), key=lambda i: pvalues[i])):
        if pvalues[i] > alpha / (m - rank):
            break
        rejected[i] = True
    return rejected


def test_holm_adjusted_rejects_exactly_what_the_step_down_procedure_rejects():
    rng = random.Random(7)
    for _ in range(500):
        ps = [rng.random() ** 4 for _ in range(rng.randint(1, 12))]
        for alpha in (0.01, 0.05):
            assert holm(ps, alpha) == _step_down(ps, alpha)
    assert holm_adjusted([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])


def test_the_budget_keeps_the_family_wise_false_alarm_rate_under_one_percent():
    # under the null every exact test's p-value is uniform (or larger, which alarms less). For m
    # independent tests Holm alarms exactly when the smallest p is at most alpha / m, with
    # probability 1 - (1 - alpha / m)^m <= alpha: 20000 simulated verify runs of 9 tests agree
    m, runs = 9, 20000
    exact = 1 - (1 - FAMILY_ALPHA / m) ** m
    assert exact <= FAMILY_ALPHA
    rng = random.Random(2024)
    alarms = sum(any(holm([rng.random() for _ in range(m)], FAMILY_ALPHA)) for _ in range(runs))
    interval = scipy.stats.binomtest(alarms, runs).proportion_ci(0.999)
    assert interval.low <= exact <= interval.high


def _check(id, criteria, *ps):
    tests = [statistical_test(f"t{i}", "exact", "n", p) for i, p in enumerate(ps)]
    return Check(id, id, 0.0, "", "", criteria, {"criteria_passed": criteria,
                                                 "statistical_tests": tests})


def test_apply_budget_judges_every_check_in_one_family():
    plain = Check("plain", "plain", 0.0, "", "", True, {})
    lean = _check("lean", True, 0.0004, 0.5)          # 0.0004 * 5 = 0.002 <= 0.01: rejected
    near = _check("near", True, 0.004)                # 0.004 * 4 = 0.016 > 0.01: not rejected
    broken = _check("broken", False, 0.9, 0.8)        # its criteria fail, whatever its tests say
    budget = apply_budget([plain, lean, near, broken])
    assert [lean.passed, near.passed, broken.passed, plain.passed] == [False, True, False, True]
    assert budget["rejected"] == 1 and len(budget["tests"]) == 5
    assert lean.details["statistical_tests"][0]["holm_adjusted_p"] == pytest.approx(0.002)
    # the same p-value at a threshold of its own (5 %) would have failed "near"
    assert 0.004 < 0.05


def test_brackets_within_a_step_allow_one_cell_and_no_more():
    grid = (0.0, 2.0, 4.0, 6.0, 8.0)
    assert brackets_within_a_step([2.0, 4.0], [2.0, 4.0], grid)
    assert brackets_within_a_step([2.0, 4.0], [4.0, 6.0], grid)
    assert not brackets_within_a_step([2.0, 4.0], [6.0, 8.0], grid)
    assert brackets_within_a_step([None, 0.0], [0.0, 2.0], grid)      # below the grid's first
    assert not brackets_within_a_step([None, 0.0], [2.0, 4.0], grid)
    assert brackets_within_a_step(None, None, grid)                   # never crossed on either
    assert not brackets_within_a_step(None, [2.0, 4.0], grid)


def test_the_nearest_change_is_a_set_within_the_scores_noise():
    # a near-tie that one argmin splits between the two runs: Cb x0.01 and Cb x0.1
    first = [{"change": "Cb x0.01", "score": 0.100}, {"change": "Cb x0.1", "score": 0.104},
             {"change": "Kc x10", "score": 0.300}]
    second = [{"change": "Cb x0.1", "score": 0.101}, {"change": "Cb x0.01", "score": 0.103},
              {"change": "Kc x10", "score": 0.301}]
    noise, sets = nearest_within_noise(first, second)
    assert noise == pytest.approx(0.003)
    # RK4's best is Cb x0.01 and Cb x0.1 is 0.004 behind it; the adaptive solver's best is Cb x0.1
    # and Cb x0.01 is 0.002 behind: one argmin each would part, the sets share Cb x0.01
    assert sets == {"rk4": ["Cb x0.01"], "adaptive": ["Cb x0.01", "Cb x0.1"]}
    # two runs that disagree on every change make a noise that swallows every change: the
    # check then requires each set to be a minority of the changes, which these are not
    far = [{"change": "Kc x10", "score": 0.05}, {"change": "Cb x0.1", "score": 0.3}]
    near = [{"change": "Kc x10", "score": 0.32}, {"change": "Cb x0.1", "score": 0.05}]
    noise, sets = nearest_within_noise(far, near)
    assert noise == pytest.approx(0.27)
    assert all(2 * len(members) >= len(far) for members in sets.values())


def test_a_sweep_run_is_on_the_boundary_only_beside_a_force_where_the_verdict_changes():
    from rotordrop.checks.adaptive_checks import _on_the_force_line_boundary

    def row(force, whirl, form="whirl"):
        return {"control": "velocity", "force_N": force, "sustained_backward_whirl": whirl,
                "response_form": form}
    line = [row(0.0, True), row(2.0, True), row(4.0, False, "jump"), row(6.0, False, "jump"),
            row(8.0, False, "jump")]
    beside = {f for f in (0.0, 2.0, 4.0, 6.0, 8.0)
              if _on_the_force_line_boundary(line, "velocity", f)}
    assert beside == {2.0, 4.0}
