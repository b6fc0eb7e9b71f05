"""Global sensitivity (rotordrop.studies.sensitivity, `rotordrop sensitivity`): the pipeline on
the Ishigami function against its analytic indices, a factor that cannot act getting exactly
zero, seeds, resumes, per-station outputs, and bad input refused before any drop."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.studies.sensitivity import (check_method, factors_of, ishigami, ishigami_indices,
                                           ishigami_study)

TWO_PI = repr(2 * math.pi)
# psi0 decides the first impacts; T_ambient moves only the temperatures (thermal = off)
DROPS = dict(control="velocity", force=10.0, samples=2, duration=0.02, solver="adaptive",
             record_every=1000, workers=1,
             vary=[f"psi0=uniform:0:{TWO_PI}", "T_ambient=uniform:280:320"])


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_ishigami_closed_form_against_a_quadrature():
    # the variances by quadrature: the periodic rule (exact for trigonometric polynomials) in
    # x1 and x2, Gauss-Legendre (exact for x3^8) in x3
    g = np.linspace(-math.pi, math.pi, 64, endpoint=False)
    nodes, weights = np.polynomial.legendre.leggauss(8)
    x1, x2, x3 = np.meshgrid(g, g, math.pi * nodes, indexing="ij")
    y = ishigami(np.stack([x1.ravel(), x2.ravel(), x3.ravel()], axis=1)).reshape(x1.shape)
    w = np.broadcast_to(weights / weights.sum(), y.shape) / (64 * 64)

    def mean(v, axes):
        return (v * w).sum(axis=axes) / w.sum(axis=axes)

    total = (w * (y - (w * y).sum()) ** 2).sum()
    parts = [mean(y, (1, 2)), mean(y, (0, 2)), mean(y, (0, 1))]
    marginals = [w.sum(axis=(1, 2)), w.sum(axis=(0, 2)), w.sum(axis=(0, 1))]
    s1 = [(m * (p - (m * p).sum()) ** 2).sum() / total for p, m in zip(parts, marginals)]
    exact = ishigami_indices()
    assert s1 == pytest.approx(exact["S1"], abs=1e-12)
    assert exact["S1"] == pytest.approx([0.314, 0.442, 0.0], abs=5e-4)  # published, rounded
    assert exact["ST"] == pytest.approx([0.558, 0.442, 0.244], abs=5e-4)


def test_ishigami_through_the_pipeline_within_the_intervals(tmp_path):
    summary = ishigami_study(tmp_path, samples=512, seed=3)
    est = summary["indices"]["ishigami"]
    exact = ishigami_indices()
    for index in ("S1", "ST"):
        for j in range(3):
            assert abs(est[index][j] - exact[index][j]) <= est[index + "_conf"][j], (index, j)
    # the dummy x4 is read by nothing: its indices are zero, not merely small
    assert est["S1"][3] == 0.0 and est["ST"][3] == 0.0
    assert summary["runs"] == 512 * (2 * 4 + 2)
    rows = read_csv(tmp_path / "indices.csv")
    assert list(rows[0]) == ["output", "parameter", "S1", "S1_conf", "ST", "ST_conf"]
    assert [r["parameter"] for r in rows] == ["x1", "x2", "x3", "x4"]
    pairs = read_csv(tmp_path / "second_order.csv")
    assert list(pairs[0]) == ["output", "parameter_1", "parameter_2", "S2", "S2_conf"]
    assert len(pairs) == 6
    # x1 and x3 interact (the b x3^4 sin x1 term): S13 = ST1 - S1 analytically
    s13 = next(float(r["S2"]) for r in pairs if (r["parameter_1"], r["parameter_2"])
               == ("x1", "x3"))
    assert s13 == pytest.approx(exact["ST"][0] - exact["S1"][0], abs=0.15)


def test_morris_screens_the_dummy_out_exactly(tmp_path):
    summary = ishigami_study(tmp_path, samples=20, method="morris", seed=1)
    s = summary["indices"]["ishigami"]
    assert s["mu_star"][3] == 0.0 and s["sigma"][3] == 0.0
    assert min(s["mu_star"][:3]) > 1.0  # each of x1..x3 moves the function by units
    assert list(read_csv(tmp_path / "indices.csv")[0]) == [
        "output", "parameter", "mu_star", "mu_star_conf", "sigma"]


def test_the_seed_decides_the_files(tmp_path):
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        ishigami_study(tmp_path / name, samples=64, seed=seed)
    a, b, c = ((tmp_path / n / "indices.csv").read_bytes() for n in "abc")
    assert a == b and a != c
    assert (tmp_path / "a" / "samples.csv").read_bytes() == \
        (tmp_path / "b" / "samples.csv").read_bytes()


@pytest.fixture(scope="module")
def drops(tmp_path_factory):
    out = tmp_path_factory.mktemp("sens")
    return out, rd.sensitivity(**DROPS, out=out / "one")


def test_a_factor_that_cannot_act_gets_exactly_zero(drops):
    _, summary = drops
    t_ambient = summary["factors"].index("T_ambient=uniform:280:320")
    for output in ("max_radial_force_N", "mean_radial_force_N", "friction_heat_J"):
        s = summary["indices"][output]
        assert s["S1"][t_ambient] == 0.0 and s["ST"][t_ambient] == 0.0, output
        assert s["ST"][1 - t_ambient] > 0.0
    # the flash temperature stands on the bulk temperature, which starts at T_ambient
    assert summary["indices"]["max_flash_temperature_K"]["ST"][t_ambient] > 0.0


def test_files_hold_the_samples_and_every_drop(drops):
    out, summary = drops
    one = out / "one"
    samples = read_csv(one / "samples.csv")
    outputs = read_csv(one / "outputs.csv")
    assert len(samples) == len(outputs) == summary["runs"] == 2 * (2 * 2 + 2)
    assert list(samples[0]) == ["run", "case", "psi0", "T_ambient"]
    rows = [json.loads(line) for line in (one / "results.jsonl").read_text().splitlines()]
    by_case = {row["case"]: row for row in rows}
    for sample, output in zip(samples, outputs):
        row = by_case[sample["case"]]
        assert row["psi0"] == float(sample["psi0"])  # the drop ran the sampled value
        assert float(output["max_radial_force_N"]) == row["max_radial_force_N"]
        assert float(output["friction_heat_J"]) == pytest.approx(
            sum(row["friction_heat_J"].values()), rel=1e-15)
    # with two factors Saltelli's BA_1 and AB_2 coincide: 8 distinct drops of 12 samples
    assert summary["drops"] == len(by_case) == 8
    problem = json.loads((one / "problem.json").read_text())
    assert problem["names"] == ["psi0", "T_ambient"] and problem["runs"] == 12


def test_a_resumed_study_writes_the_same_indices(drops):
    out, _ = drops
    other = out / "resumed"
    rd.sensitivity(**DROPS, out=other)
    cases = sorted((other / "cases").glob("*.json"))
    for path in cases[::2]:
        path.unlink()
    (other / "indices.csv").unlink()
    again = rd.sensitivity(**DROPS, out=other)
    assert again["drops_run"] == len(cases[::2])
    for name in ("indices.csv", "second_order.csv", "outputs.csv"):
        assert (other / name).read_bytes() == (out / "one" / name).read_bytes(), name


def test_dask_writes_the_local_indices(drops, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out, _ = drops
    remote = {k: v for k, v in DROPS.items() if k != "workers"}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        rd.sensitivity(**remote, out=tmp_path, scheduler=cluster.scheduler_address)
    assert (tmp_path / "indices.csv").read_bytes() == (out / "one" / "indices.csv").read_bytes()


def test_two_stations_give_each_station_its_outputs(tmp_path):
    summary = rd.sensitivity(rotor="flywheel", control="velocity", force=40.0, samples=2,
                             duration=0.01, solver="adaptive", record_every=1000, workers=1,
                             vary=[f"rotor.psi0=uniform:0:{TWO_PI}", "tdb.A.mu_d=uniform:0.2:0.3"],
                             out=tmp_path)
    names = set(summary["indices"]) | set(summary["skipped"])
    for station in ("A", "B"):
        assert f"{station}.max_radial_force_N" in names
        assert f"{station}.sustained_backward_whirl" in names


@pytest.mark.parametrize("vary, extra, message", [
    ([f"psi0=uniform:0:{TWO_PI}"], [], "two factors or more"),
    ([f"psi0=uniform:0:{TWO_PI}", "mu_d=uniform:0.2:0.3"], ["--samples", "6"],
     "power of 2"),
    ([f"psi0=uniform:0:{TWO_PI}", "mu_q=uniform:0.2:0.3"], [], "unknown parameter 'mu_q'"),
    ([f"psi0=normal:3:1", "mu_d=uniform:0.2:0.7"], ["--method", "morris"],
     "uniform factors"),
    ([f"psi0=uniform:0:{TWO_PI}", "mu_d=uniform:0.2:0.7"], [], "mu_s"),
])
def test_bad_input_is_one_line_and_exit_2_before_any_drop(tmp_path, capsys, vary, extra,
                                                          message):
    from rotordrop.cli import main
    out = tmp_path / "out"
    argv = ["sensitivity", "--duration", "0.01", "--out", str(out), "--samples", "4"] + extra
    for text in vary:
        argv += ["--vary", text]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_the_command_refuses_with_one_line_and_no_traceback(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "rotordrop", "sensitivity", "--samples", "3",
                           "--vary", f"psi0=uniform:0:{TWO_PI}", "--vary", "Kc=uniform:4e8:6e8",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr == ("rotordrop: error: --samples 3 is not allowed with --method sobol: "
                           "Saltelli's scheme needs a power of 2 >= 2 (2, 4, 8, ...)\n")
    assert not out.exists()


def test_the_api_validates_as_the_command():
    factors = factors_of({"psi0": f"uniform:0:{TWO_PI}", "fm": "uniform:9:11"})
    assert [f.key for f in factors] == ["psi0", "fm"]
    with pytest.raises(ParameterError, match="power of 2"):
        check_method("sobol", 3, factors)
    with pytest.raises(ParameterError, match="--method 'fast'"):
        check_method("fast", 4, factors)
    with pytest.raises(ParameterError, match="LOW < HIGH"):
        check_method("sobol", 4, factors_of(["psi0=uniform:1:1", "fm=uniform:9:11"]))


def test_fm_is_the_force_of_each_drop():
    from rotordrop.studies.sensitivity import make_cases, sample
    from rotordrop.solvers import solver_options
    factors = factors_of([f"psi0=uniform:0:{TWO_PI}", "fm=uniform:9:11"])
    x = sample(factors, 4, "sobol", 0)
    cases = make_cases(factors, x, "velocity", 40.0, {}, 0.01, 1e-6, 10, solver_options("rk4"),
                       None)
    assert [c["force_N"] for c in cases] == [float(v) for v in x[:, 1]]
    assert [c["params"]["psi0"] for c in cases] == [float(v) for v in x[:, 0]]
    assert all("fm" not in c["params"] for c in cases)
