"""Validation against the literature: the paper's three drops (its section 4.3; docs/model.md).

Tolerances are the ones the Core issue states: for the controlled cases the average radial force
within 5 % and the maximum within 25 % of the paper. The uncontrolled case does not reproduce the
paper's peak; those tests state the figure we measure and why, as strict xfails that fail loudly
the day the figure moves to the paper's.
"""

import pytest

from rotordrop.paper import PAPER

STATIC_LOAD_N = (4.0 + 1.6) * 9.81  # (Md + Ms) g, D1


def rel(measured, reference):
    return abs(measured - reference) / reference


@pytest.mark.parametrize("control", ["velocity", "whirl"])
def test_controlled_average_force_within_5_percent(paper_runs, control):
    m = paper_runs[control].metrics
    assert rel(m["mean_radial_force_N"], PAPER[control]["mean_radial_force_N"]) < 0.05


@pytest.mark.parametrize("control", ["velocity", "whirl"])
def test_controlled_max_force_within_25_percent(paper_runs, control):
    m = paper_runs[control].metrics
    assert rel(m["max_radial_force_N"], PAPER[control]["max_radial_force_N"]) < 0.25


@pytest.mark.parametrize("control", ["velocity", "whirl"])
def test_controlled_no_sustained_backward_whirl(paper_runs, control):
    m = paper_runs[control].metrics
    assert not m["sustained_backward_whirl"]
    assert m["longest_stretch_s"]["backward_whirl"] < 0.1
    assert m["backward_whirl_s"] < 0.1
    assert m["response_form"] != "backward_whirl"


@pytest.mark.parametrize("control", ["velocity", "whirl"])
def test_controlled_average_is_the_static_load(paper_runs, control):
    """D1: with the journal's own weight Ms g the controlled averages settle at (Md + Ms) g."""
    assert rel(paper_runs[control].metrics["mean_radial_force_N"], STATIC_LOAD_N) < 0.05


def test_uncontrolled_enters_sustained_backward_whirl(paper_runs):
    m = paper_runs["none"].metrics
    assert m["sustained_backward_whirl"]
    assert m["response_form"] == "backward_whirl"
    # the whirl lasts seconds, not a few bounces: an independent implementation of the model
    # whirls until about 2.2 s
    assert m["backward_whirl_s"] > 1.0
    assert m["backward_whirl_revolutions"] > 50


def test_uncontrolled_matches_the_independent_implementation(paper_runs):
    """An independent implementation of the model gets about 1.6 kN / 470 N for this case."""
    m = paper_runs["none"].metrics
    assert rel(m["max_radial_force_N"], 1600.0) < 0.25
    assert rel(m["mean_radial_force_N"], 470.0) < 0.05


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced: we measure 1.61 kN against the paper's 11.78 kN (-86 %); an independent "
    "implementation of the model measures 1.6 kN too. The peak of a chaotic whirl is set by the "
    "ring and its support; the report's discrepancy study asks which single change of Table 1 "
    "would give the paper's."))
def test_uncontrolled_max_force_as_in_paper(paper_runs):
    m = paper_runs["none"].metrics
    assert rel(m["max_radial_force_N"], PAPER["none"]["max_radial_force_N"]) < 0.25


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced: we measure 470 N against the paper's 562.5 N (-16 %), as the independent "
    "implementation of the model does: our backward whirl ends at about 2.4 s and the rotor then "
    "rests at (Md + Ms) g = 54.9 N."))
def test_uncontrolled_average_force_as_in_paper(paper_runs):
    m = paper_runs["none"].metrics
    assert rel(m["mean_radial_force_N"], PAPER["none"]["mean_radial_force_N"]) < 0.05
