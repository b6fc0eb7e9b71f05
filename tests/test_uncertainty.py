"""Sampled sweeps: distributions, common random numbers, the Wilson interval, probability.csv,
design_force.json, determinism across workers, seeds, resumes and Dask."""

import csv
import json
import math
import subprocess
import sys

import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.studies.uncertainty import Z95, draws, distributions, wilson

SAMPLED = dict(controls=("velocity", "whirl"), grid=[("force", [0.0, 20.0])], samples=4,
               seed=7, vary={"psi0": "uniform:0:6.283185", "mu_d": "normal:0.3:0.02"},
               duration=0.05, record_every=1000, rrd=False)


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_wilson_interval_against_its_closed_forms():
    # no success in n: p = 0, the upper bound is z^2 / (n + z^2)
    p, low, high = wilson(0, 100)
    assert (p, low) == (0.0, 0.0)
    assert high == pytest.approx(Z95 ** 2 / (100 + Z95 ** 2), rel=1e-12)  # 0.0370
    # half of n: symmetric about 1/2, half-width z sqrt(n/4 + z^2/4) / (n + z^2)
    p, low, high = wilson(5, 10)
    half = Z95 * math.sqrt(10 / 4 + Z95 ** 2 / 4) / (10 + Z95 ** 2)
    assert p == 0.5 and low == pytest.approx(0.5 - half) and high == pytest.approx(0.5 + half)
    assert (low, high) == pytest.approx((0.2366, 0.7634), abs=1e-4)  # tabulated
    assert wilson(10, 10)[2] == 1.0
    # with 100 samples and no whirl p_high is below 5 % but cannot go below 1 %
    assert 0.01 < wilson(0, 100)[2] < 0.05 and wilson(0, 400)[2] < 0.01


def test_draws_follow_the_seed_and_the_sample_alone():
    dists = distributions({"psi0": "uniform:0:6.283185", "omega0": "normal:1000:50"})
    a, b = draws(dists, 50, seed=3), draws(dists, 50, seed=3)
    assert a == b
    assert draws(dists, 50, seed=4) != a
    assert draws(dists, 10, seed=3) == a[:10]  # sample j does not depend on how many
    psi = [d["psi0"] for d in a]
    assert 0 <= min(psi) and max(psi) <= 6.283185
    lognormal = draws(distributions({"Chx": "lognormal:2:0.5"}), 2000, seed=0)
    assert sorted(d["Chx"] for d in lognormal)[1000] == pytest.approx(2.0, rel=0.05)


@pytest.fixture(scope="module")
def sampled(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc")
    return out, rd.sweep(**SAMPLED, out=out / "one", workers=1)


def test_rows_carry_the_sample_and_common_random_numbers(sampled):
    _, result = sampled
    rows = result["rows"]
    assert len(rows) == 2 * 2 * 4
    by_sample = {}
    for row in rows:
        by_sample.setdefault(row["sample"], set()).add((row["psi0"], row["mu_d"]))
        assert row["params"]["psi0"] == row["psi0"]
    # sample j is the same draw at every grid point (both strategies, both forces)
    assert all(len(v) == 1 for v in by_sample.values()) and len(by_sample) == 4


def test_probability_table_and_design_force(sampled):
    out, result = sampled
    table = read_csv(out / "one" / "probability.csv")
    assert [k for k in table[0]][:7] == ["control", "force_N", "samples", "backward_whirl", "p",
                                        "p_low", "p_high"]
    assert "form_jump_p_high" in table[0] and "form_backward_whirl" in table[0]
    for row in table:
        n, k = int(row["samples"]), int(row["backward_whirl"])
        p, low, high = wilson(k, n)
        assert n == 4 and float(row["p"]) == p
        assert float(row["p_low"]) == pytest.approx(low) and float(row["p_high"]) == \
            pytest.approx(high)
        forms = sum(int(row[f"form_{f}"]) for f in ("free_flight", "oscillation", "jump",
                                                    "forward_whirl", "backward_whirl"))
        assert forms == n
    design = json.loads((out / "one" / "design_force.json").read_text())
    assert set(design) == {"velocity", "whirl"}
    # four samples cannot put p_high below 5 %: z^2 / (4 + z^2) = 0.49
    assert design["velocity"]["force_N_p_high_below_5pct"] is None
    assert design["velocity"]["smallest_resolvable_p_high"] == pytest.approx(0.4899, abs=1e-4)


def test_same_seed_same_table_whatever_the_workers_and_a_resume(sampled):
    out, first = sampled
    rd.sweep(**SAMPLED, out=out / "two", workers=2)
    assert read_csv(out / "two" / "probability.csv") == read_csv(out / "one" / "probability.csv")
    again = rd.sweep(**SAMPLED, out=out / "two", workers=2)
    assert again["cases_run"] == 0
    assert read_csv(out / "two" / "probability.csv") == read_csv(out / "one" / "probability.csv")
    other = rd.sweep(**{**SAMPLED, "seed": 8}, out=out / "three", workers=1)
    assert [r["psi0"] for r in other["rows"]] != [r["psi0"] for r in first["rows"]]


def test_dask_gives_the_local_probability_table(sampled, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out, _ = sampled
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        rd.sweep(**SAMPLED, out=tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert read_csv(tmp_path / "dask" / "probability.csv") == \
        read_csv(out / "one" / "probability.csv")


@pytest.mark.parametrize("vary, words", [
    ({"psi0": "triangular:0:1"}, ["psi0='triangular:0:1'", "uniform:LOW:HIGH"]),
    ({"mu_d": "normal:0.3:0"}, ["SD=0 must be > 0"]),
    ({"mu_d": "normal:0.3:-0.1"}, ["SD=-0.1 must be > 0"]),
    ({"psi0": "uniform:2:1"}, ["LOW=2 > HIGH=1"]),
    ({"Kx": "uniform:1:2"}, ["'Kx'", "Khx"]),
    ({"friction_law": "uniform:0:1"}, ["'friction_law'", "numeric parameter"]),
    ({"Chx": "lognormal:0:1"}, ["MEDIAN=0"]),
    ({"mu_d": "normal:0.3:0.5"}, ["sample", "drew a value", "mu_d="]),
])
def test_bad_distributions_are_refused_before_any_case_runs(tmp_path, vary, words):
    with pytest.raises(ParameterError) as info:
        rd.sweep(**{**SAMPLED, "vary": vary, "samples": 50}, out=tmp_path / "bad")
    for word in words:
        assert word in str(info.value), str(info.value)
    assert not list(tmp_path.rglob("cases/*.json"))


@pytest.mark.parametrize("args, words", [
    (["--vary", "psi0=uniform:0:1"], ["--vary", "without --samples"]),
    (["--samples", "0", "--vary", "psi0=uniform:0:1"], ["samples=0"]),
    (["--samples", "3", "--vary", "psi0"], ["--vary 'psi0'", "KEY=uniform"]),
    (["--samples", "3", "--vary", "psi0=normal:0:-1"], ["SD=-1"]),
    (["--samples", "3", "--seed", "x", "--vary", "psi0=uniform:0:1"], ["--seed='x'", ">= 0"]),
])
def test_bad_sampling_flags_are_one_line_exit_2(tmp_path, args, words):
    proc = subprocess.run([sys.executable, "-m", "rotordrop", "sweep", "--grid", "force=0,10",
                           "--duration", "0.01", "--no-rrd", "--out", str(tmp_path / "s"),
                           *args], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    for word in words:
        assert word in lines[0], lines[0]


def test_fisher_and_holm_against_hand_computed_values():
    """Fisher's exact test on [[3, 0], [0, 3]]: of the C(6, 3) = 20 tables with these margins,
    the two as extreme have probability 1/20 each, so p = 0.1. Holm at 0.05 over
    (0.01, 0.04, 0.03, 0.005): 0.005 <= 0.0125 and 0.01 <= 0.0167 are rejected, 0.03 > 0.025
    stops the procedure."""
    from rotordrop.studies.uncertainty import compare_studies, holm, two_proportion_p
    assert two_proportion_p(3, 3, 0, 3) == pytest.approx(0.1, rel=1e-12)
    assert two_proportion_p(5, 10, 5, 10) == pytest.approx(1.0)
    assert holm([0.01, 0.04, 0.03, 0.005]) == [True, False, False, True]
    assert holm([0.2, 0.3]) == [False, False]
    first = [{"control": "whirl", "force_N": 10.0, "backward_whirl": 3, "samples": 3},
             {"control": "whirl", "force_N": 12.0, "backward_whirl": 40, "samples": 100}]
    second = [{"control": "whirl", "force_N": 12.0, "backward_whirl": 5, "samples": 100},
              {"control": "whirl", "force_N": 10.0, "backward_whirl": 0, "samples": 3}]
    rows = compare_studies(first, second)
    assert [r["differ"] for r in rows] == [False, True]   # p = 0.1 stands; 40 % against 5 % not


def test_mcnemar_against_hand_computed_values():
    """McNemar's exact test: of n cells that part, k one way; under one distribution k is
    Binomial(n, 1/2). 0 of 5: each tail has 1/32, so p = 2/32 = 0.0625; 1 of 6: each tail
    (0 or 1, 5 or 6) has 7/64, so p = 14/64; 2 of 4 is the middle: p = 1."""
    from rotordrop.studies.uncertainty import paired_p
    assert paired_p(0, 5) == pytest.approx(0.0625, rel=1e-12)
    assert paired_p(5, 0) == pytest.approx(0.0625, rel=1e-12)
    assert paired_p(1, 5) == pytest.approx(14 / 64, rel=1e-12)
    assert paired_p(2, 2) == pytest.approx(1.0)
    assert paired_p(0, 0) == 1.0


def test_the_paired_test_sees_a_lean_that_the_unpaired_one_cannot():
    """100 samples of one cell: the first study whirls at samples 0-59, the second at 0-51
    (as CSV rows, strings). Unpaired, 60 against 52 of 100 is well within chance (Fisher's
    p > 0.3); paired, all 8 samples that part go one way: McNemar's p = 2 / 2^8. A second cell
    where 4 part each way stays at p = 1."""
    from rotordrop.studies.uncertainty import compare_paired, two_proportion_p

    def rows(whirls, force):
        return [{"control": "whirl", "force_N": str(force), "sample": str(j),
                 "sustained_backward_whirl": str(j in whirls)} for j in range(100)]

    first = rows(range(60), 10.0) + rows(range(0, 20), 12.0)
    second = rows(range(52), 10.0) + rows(range(4, 24), 12.0)
    assert two_proportion_p(60, 100, 52, 100) > 0.3
    cells = {r["force_N"]: r for r in compare_paired(first, second)}
    assert (cells[10.0]["first_only"], cells[10.0]["second_only"]) == (8, 0)
    assert cells[10.0]["p_value"] == pytest.approx(2 / 256, rel=1e-12)
    assert (cells[12.0]["first_only"], cells[12.0]["second_only"]) == (4, 4)
    assert cells[12.0]["p_value"] == pytest.approx(1.0)
    assert cells[10.0]["differ"] and not cells[12.0]["differ"]  # 2/256 <= 0.05 / 2
    with pytest.raises(ValueError, match="sample 99"):
        compare_paired(first, second[:99])


def test_a_map_cell_on_a_boundary_has_a_neighbour_of_another_value():
    from rotordrop.checks.adaptive_checks import _on_a_boundary
    grid = [["a", "a", "b"],
            ["a", "a", "a"]]
    assert _on_a_boundary(grid, 0, 1) and _on_a_boundary(grid, 1, 2)
    assert not _on_a_boundary(grid, 1, 0) and not _on_a_boundary(grid, 0, 0)


def test_the_regime_check_runs_the_report_s_map():
    from rotordrop.checks import adaptive_checks as A
    from rotordrop.reporting.page import ReportPlan
    plan = ReportPlan()
    assert (plan.regime_x, plan.regime_y, plan.regime_s) == (A.REGIME_OMEGA0, A.REGIME_CB,
                                                             A.REGIME_S)
    assert plan.recontrol == {}   # the recontrol check runs recontrol()'s default maps
