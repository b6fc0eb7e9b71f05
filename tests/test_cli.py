"""The ``rotordrop`` command: flags, JSON keys, exit codes, one-line errors."""

import json
import subprocess
import sys

import pytest

JSON_KEYS = ["max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
             "max_penetration_m", "first_contact_s", "contact_fraction",
             "backward_whirl_revolutions", "forward_whirl_revolutions", "response_form", "forms",
             "final_spin_rad_s", "energy", "steps", "wall_s", "status", "params", "control",
             "force_N", "duration_s", "dt_s", "version"]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_simulate_writes_json_with_the_issue_keys(tmp_path):
    out = tmp_path / "run.json"
    proc = run("simulate", "--control", "whirl", "--force", "30", "--duration", "0.02",
               "--dt", "1e-6", "--record-every", "50", "--set", "Chx=5", "--set", "mu_d=0.25",
               "--name", "cli-test", "--json", str(out), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for key in JSON_KEYS:
        assert key in data, key
    assert data["status"] == "ok"
    assert data["control"] == "whirl" and data["force_N"] == 30.0
    assert data["params"]["Chx"] == 5.0 and data["params"]["mu_d"] == 0.25
    assert data["steps"] == 20_000
    assert all(set(s) == {"start_s", "end_s", "form"} for s in data["forms"])
    assert "max radial force" in proc.stdout


def test_params_file(tmp_path):
    toml = tmp_path / "rotor.toml"
    toml.write_text("Md = 5.0\nfriction_law = \"stribeck\"\n")
    out = tmp_path / "run.json"
    proc = run("simulate", "--params", str(toml), "--set", "Md=6", "--duration", "0.01",
               "--json", str(out), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["params"]["Md"] == 6.0  # --set applies after --params
    assert data["params"]["friction_law"] == "stribeck"


@pytest.mark.parametrize("args, words", [
    (["--set", "Kc=-1"], ["Kc=-1.0", "> 0"]),
    (["--set", "Kx=1"], ["Kx", "Khx"]),
    (["--set", "Rs=0.02"], ["Rs=0.02", "Rb"]),
    (["--set", "Md=nan"], ["Md=nan", "finite"]),
    (["--duration", "0"], ["duration=0.0"]),
    (["--duration", "-1"], ["duration=-1.0"]),
    (["--dt", "0"], ["dt=0.0"]),
    (["--dt", "1e-4"], ["dt=0.0001", "stable only for dt <="]),
    (["--control", "pid"], ["--control", "pid", "velocity"]),
    (["--force", "lots"], ["--force", "lots"]),
    (["--record-every", "0"], ["record_every=0"]),
    (["--record-every", "1", "--duration", "100000"], ["GiB"]),
    (["--params", "/no/such/file.toml"], ["/no/such/file.toml"]),
    (["--then", "pd"], ["then='pd'", "without switch_at"]),
    (["--switch-at", "0.3"], ["switch_at='0.3'", "without then"]),
    (["--then", "pd", "--switch-at", "later"], ["switch_at='later'", "auto"]),
    (["--set", "amb_gap=1e-4"], ["amb_gap=0.0001", "clearance"]),
    (["--set", "actuator=piezo"], ["actuator='piezo'", "ideal, magnetic"]),
    (["--set", "amb_capacity=0"], ["amb_capacity=0.0", "> 0"]),
])
def test_bad_input_is_one_line_exit_2(tmp_path, args, words):
    proc = run("simulate", "--no-rrd", *args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for word in words:
        assert word in lines[0]


def test_recontrol_sequence_through_the_command(tmp_path):
    out = tmp_path / "run.json"
    proc = run("simulate", "--set", "actuator=magnetic", "--set", "amb_capacity=150",
               "--set", "amb_off_s=0.01", "--control", "velocity", "--force", "40", "--then",
               "pd", "--switch-at", "0.02", "--duration", "0.04", "--json", str(out),
               "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for key in ("relevitated", "relevitation_time_s", "max_amb_force_N",
                "max_control_current_A", "amb_saturated_fraction", "switch_time_s"):
        assert key in data, key
    assert data["switch_time_s"] == 0.02 and data["then"] == "pd"
    assert 0.0 < data["max_amb_force_N"] <= 2 ** 0.5 * 150.0
    assert 0.0 < data["max_control_current_A"] <= 1.0
    assert "relevitated" in proc.stdout and "velocity-40N then pd" not in proc.stdout


def test_divergence_exits_3_and_keeps_the_json(tmp_path):
    out = tmp_path / "run.json"
    proc = run("simulate", "--control", "none", "--set", "Kc=1e3", "--set", "Cc=0",
               "--duration", "0.2", "--json", str(out), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 3
    data = json.loads(out.read_text())
    assert data["status"] == "diverged"


def test_params_lists_every_key():
    proc = run("params")
    assert proc.returncode == 0
    for key in ["Md", "Ks_psi", "mu_psi", "omega0", "v_eps", "contact_force", "actuator",
                "amb_capacity", "amb_gap", "amb_i0", "amb_bandwidth_hz", "pd_P", "pd_D",
                "amb_off_s"]:
        assert key in proc.stdout
