"""The recontrol study: its table, its answers, its resumption, its marking of undecided cells,
and its validation (the command and the API alike)."""

import csv
import json
import subprocess
import sys

import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.studies.recontrol_maps import CSV_COLUMNS, mark_disagreement

SMALL = dict(strategies=("pd", "velocity-pd"), capacities=(72.0, 150.0), outages=(0.0, 0.05),
             unbalances=(0.0, 3e-5), unbalance_outage_s=0.05, duration=0.4, workers=1)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("recontrol")
    return out, rd.recontrol(out=out, **SMALL)


def test_table_has_every_cell_and_the_issue_columns(small):
    out, result = small
    with open(out / "recontrol.csv", newline="") as handle:
        reader = csv.DictReader(handle)
        assert tuple(reader.fieldnames) == CSV_COLUMNS
        rows = list(reader)
    assert len(rows) == 2 * (2 + 2) * 2  # strategies x (outages + unbalances) x capacities
    assert {r["map"] for r in rows} == {"outage", "unbalance"}
    for strategy in SMALL["strategies"]:
        assert (out / f"recontrol_{strategy}.svg").read_text().lstrip().startswith("<?xml")
    summary = json.loads((out / "recontrol.json").read_text())
    assert summary["cells"] == 16 and summary["plan"]["duration_s"] == 0.4


def cell(result, where, strategy, capacity, outage, ed):
    (row,) = [r for r in result["rows"] if (r["map"], r["strategy"], r["amb_capacity_N"],
                                             r["amb_off_s"], r["ed_m"])
              == (where, strategy, capacity, outage, ed)]
    return row


def test_outcomes_follow_the_physics(small):
    _, result = small
    ed = rd.Params().ed
    # the Table 1 unbalance sends ~120 N into the journal: 72 N cannot hold the rotor up
    held_72 = cell(result, "outage", "pd", 72.0, 0.0, ed)
    assert not held_72["relevitated"] and held_72["amb_saturated_fraction"] > 0.5
    held_150 = cell(result, "outage", "pd", 150.0, 0.0, ed)
    assert held_150["relevitated"] and held_150["max_radial_force_N"] == 0.0
    # after a 50 ms outage the rotor has hit the ring; 150 N brings it back, later than t = 0.05
    back = cell(result, "outage", "pd", 150.0, 0.05, ed)
    assert back["relevitated"] and back["max_radial_force_N"] > 0.0
    assert back["relevitation_time_s"] > 0.05
    assert back["time_to_relevitate_s"] == pytest.approx(back["relevitation_time_s"] - 0.05)
    # the same drop in both maps is one case
    twin = cell(result, "unbalance", "pd", 150.0, 0.05, ed)
    assert twin["case"] == back["case"]
    # with the damping law first, the switch to pd is automatic and comes after the outage
    seq = cell(result, "outage", "velocity-pd", 150.0, 0.05, ed)
    assert seq["switch_time_s"] is not None and seq["switch_time_s"] > 0.05
    answers = {a["question"]: a["relevitated"] for a in result["answers"]}
    assert not answers["paper AMB (72 N), Table 1 unbalance: pd holds the rotor at 1000 rad/s "
                       "(no outage)"]
    assert answers["paper AMB, no unbalance (ed = 0): pd holds the rotor"]


def test_a_second_run_resumes_from_the_cache(small):
    out, first = small
    before = sorted(p.name for p in (out / "cases").iterdir())
    again = rd.recontrol(out=out, **SMALL)
    assert sorted(p.name for p in (out / "cases").iterdir()) == before
    keep = [k for k in CSV_COLUMNS]
    assert [{k: r[k] for k in keep} for r in again["rows"]] == \
           [{k: r[k] for k in keep} for r in first["rows"]]


def test_cells_whose_neighbours_disagree_are_counted():
    """A 3 x 3 map whose rotor re-levitates from the middle capacity up, with one island."""
    outcome = {(c, o): c >= 2 for c in (1, 2, 3) for o in (0, 1, 2)}
    outcome[(1, 2)] = True  # an island on the failing side
    rows = [{"map": "outage", "strategy": "pd", "amb_capacity_N": c, "amb_off_s": o,
             "ed_m": 0.0, "relevitated": v} for (c, o), v in outcome.items()]
    mark_disagreement(rows)
    count = {(r["amb_capacity_N"], r["amb_off_s"]): (r["neighbours"], r["neighbours_disagree"])
             for r in rows}
    assert count[(1, 0)] == (2, 1)      # corner: right neighbour differs
    assert count[(1, 1)] == (3, 2)      # right and the island above
    assert count[(1, 2)] == (2, 1)      # the island: only the cell below disagrees (the right agrees)
    assert count[(3, 1)] == (3, 0)      # deep in the re-levitating side
    assert count[(2, 1)] == (4, 1)


@pytest.mark.parametrize("kwargs, words", [
    (dict(strategies=("pid",)), ["strategy 'pid'", "velocity-pd"]),
    (dict(capacities=(72.0, -5.0)), ["capacities value -5.0", "> 0"]),
    (dict(outages=(0.0, 0.5), duration=0.6), ["duration=0.6", "0.7 s"]),
    (dict(damping_force=-1.0), ["damping_force=-1.0"]),
    (dict(params={"amb_gap": 1e-4}), ["amb_gap=0.0001"]),
])
def test_bad_studies_are_refused_before_any_run(tmp_path, kwargs, words):
    with pytest.raises(ParameterError) as info:
        rd.recontrol(out=tmp_path / "r", **{**SMALL, **kwargs})
    for word in words:
        assert word in str(info.value)
    assert not (tmp_path / "r").exists()


def test_the_command_runs_the_same_study(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "rotordrop", "recontrol", "--out",
                           str(tmp_path / "r"), "--strategies", "pd", "--capacities", "150",
                           "--outages", "0", "--unbalances", "0", "--unbalance-outage", "0",
                           "--duration", "0.2", "--workers", "1"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "re-levitates" in proc.stdout
    assert (tmp_path / "r" / "recontrol.csv").exists()
    bad = subprocess.run([sys.executable, "-m", "rotordrop", "recontrol", "--capacities", "a,b",
                          "--out", str(tmp_path / "x")], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "--capacities='a,b'" in bad.stderr


def test_the_api_name_is_the_function_after_its_module_is_imported():
    import rotordrop.studies.recontrol_maps  # noqa: F401
    assert callable(rd.recontrol) and rd.recontrol.__name__ == "recontrol"
