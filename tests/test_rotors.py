"""Rotors beyond one plane: the rotor file, the structure engine against physics (conservation,
momentum, symmetry, free fall, nutation, closed-loop modes), and the command.

The engine is checked against what does not come from its own code: conservation on the paper's
rotor, the closed forms for the rigid rotor, Newton's laws written out for a rigid body, and
scipy's DOP853 on the engine's right-hand side (the plain transcription of the paper's equations
on the paper's rotor is tests/test_plain_transcription.py's).
"""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.stations.amb import law_at
from rotordrop.checks import rotor_checks
from rotordrop.recording import energy_rows
from rotordrop.rotors import Rotor
from rotordrop.rotors.structure import Layout, build, initial_state, prepare

ISSUE_FILE = """
[rotor]
kind = "rigid"
M = 11.2            # kg; also Jp, Jt (kg m^2), Cd, Cd_psi, Td, w_eps, omega0, psi0
Jp = 0.056
Jt = 0.030
[[unbalance]]       # repeatable: me (kg m), z (m from the centre of mass), phase (rad)
me = 1.2e-4
z = 0.0
phase = 0.0
[tdb.A]             # and [tdb.B]: z (m) and any Table 1 ring or contact key, offset_x, offset_y
z = -0.08
[tdb.B]
z = 0.12
offset_x = 1e-5
Kc = 1e9
[amb.A]             # and [amb.B]: z (m) and any actuator key (amb_capacity, pd_P, ...)
z = -0.06
[amb.B]
z = 0.10
amb_capacity = 150.0
"""


def command(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, timeout=timeout)


# --- the rotor file ------------------------------------------------------------------------------
def test_the_rotor_file_of_the_issue_reads_with_its_names():
    rotor = Rotor.from_toml(ISSUE_FILE, name="mine")
    assert rotor.kind == "rigid" and rotor.values == {"M": 11.2, "Jp": 0.056, "Jt": 0.030}
    assert rotor.unbalances == ({"me": 1.2e-4, "z": 0.0, "phase": 0.0},)
    assert rotor.tdb["B"] == {"z": 0.12, "offset_x": 1e-5, "Kc": 1e9}
    assert rotor.amb["B"]["amb_capacity"] == 150.0
    s = build(rotor, rd.Params())
    # a station's own key overrides the run's; the others are the run's (Table 1)
    b = next(x for x in s.tdb if x.name == "B")
    assert b.params.Kc == 1e9 and b.params.Kb == rd.Params().Kb and b.offset == (1e-5, 0.0)
    assert next(x for x in s.amb if x.name == "B").params.amb_capacity == 150.0


def test_the_shipped_rotors_are_models_table():
    """The values of docs/model.md's table of rotors beyond one plane."""
    table = {"rigid-symmetric": (11.2, 0.007, 0.10, (-0.15, 0.15), (-0.12, 0.12),
                                 [(2.4e-4, 0.0, 0.0)]),
             "flywheel": (11.2, 0.056, 0.030, (-0.08, 0.12), (-0.06, 0.10),
                          [(1.2e-4, 0.0, 0.0), (6e-5, -0.05, 0.0), (6e-5, 0.05, math.pi)])}
    for name, (m, jp, jt, tdb, amb, unbalances) in table.items():
        r = Rotor.load(name)
        assert (r.values["M"], r.values["Jp"], r.values["Jt"]) == (m, jp, jt)
        assert tuple(v["z"] for v in r.tdb.values()) == tdb
        assert tuple(v["z"] for v in r.amb.values()) == amb
        assert [v for u in r.unbalances for v in (u["me"], u["z"], u["phase"])] == pytest.approx(
            [v for u in unbalances for v in u])
        assert (r.values["Cd"], r.values["Cd_psi"], r.values["Td"], r.values["omega0"]) == (
            2.0, 0.0004, 0.4, 1000.0)


@pytest.mark.parametrize("change, words", [
    (("kind = \"rigid\"", "kind = \"rigid\"\nMass = 3.0"), ["'Mass'", "M, Jp, Jt"]),
    (("z = -0.08", "zz = -0.08"), ["'zz'", "z, offset_x"]),
    (("[tdb.B]\nz = 0.12\n", "[tdb.B]\n"), ["[tdb.B]", "z is missing"]),
    (("Kc = 1e9", "Rb = 0.0148"), ["Rb=0.0148", "Rs", "smaller"]),
    (("me = 1.2e-4", "me = -1.2e-4"), ["me=-0.00012", ">= 0"]),
    (("Jp = 0.056", "Jp = 0.0"), ["Jp=0.0", "> 0"]),
    (("Jt = 0.030", "Jt = -1.0"), ["Jt=-1.0", "> 0"]),
    (("Jt = 0.030", "Jt = 0.027"), ["Jp=0.056", "Jt=0.027", "Jp <= 2 Jt"]),
    (("[amb.A]", "[amc.A]"), ["[amc]", "[amb.NAME]"]),
    (("M = 11.2  ", "M = \"heavy\"  "), ["M='heavy'", "number"]),
])
def test_a_bad_rotor_file_is_one_line_naming_the_key(change, words):
    text = ISSUE_FILE.replace(*change)
    assert text != ISSUE_FILE
    with pytest.raises(rd.ParameterError) as error:
        Rotor.from_toml(text, name="bad")
    message = str(error.value)
    assert "\n" not in message
    for word in words:
        assert word in message, message


def test_a_station_outside_the_rotor_is_allowed_a_clearance_of_zero_is_not():
    far = ISSUE_FILE.replace("[tdb.B]\nz = 0.12", "[tdb.B]\nz = 2.5")
    assert Rotor.from_toml(far).tdb["B"]["z"] == 2.5
    with pytest.raises(rd.ParameterError, match="Rs"):
        Rotor.from_toml(ISSUE_FILE.replace("Kc = 1e9", "Rs = 0.015"))


def test_set_changes_one_key_of_the_rotor_and_refuses_what_it_has_not():
    rotor = Rotor.load("flywheel")
    changed = rotor.replace({"tdb.B.offset_x": 1e-4, "rotor.Jt": 0.05})
    assert changed.tdb["B"]["offset_x"] == 1e-4 and changed.values["Jt"] == 0.05
    assert rotor.tdb["B"] == {"z": 0.12}  # the original is untouched
    for key, word in (("tdb.C.Kc", "tdb.C"), ("rotor.Md", "rotor keys"),
                      ("unbalance.4.me", "3 unbalances"), ("tdb.A.amb_capacity", "keys are")):
        with pytest.raises(rd.ParameterError, match=word.replace(".", r"\.")):
            rotor.replace({key: 1.0})
            from rotordrop.rotors.description import key_kind
            key_kind(key, rotor)


def test_a_paper_rotor_key_is_refused_with_another_rotor():
    with pytest.raises(rd.ParameterError, match="rotor.psi0"):
        rd.simulate({"psi0": 1.0}, rotor="flywheel", duration=1e-3, rrd=False)
    with pytest.raises(rd.ParameterError, match="Md"):
        rd.simulate({"Md": 5.0}, rotor="flywheel", duration=1e-3, rrd=False)


def test_the_command_lists_and_shows_rotors_and_refuses_bad_ones(tmp_path):
    listed = command("rotors")
    assert listed.returncode == 0
    assert [line.split()[0] for line in listed.stdout.splitlines()] == [
        "paper", "rigid-symmetric", "flywheel", "vertical-flywheel", "ross-example",
        "ross-example-bearings"]
    shown = command("rotor", "show", "flywheel", "--set", "tdb.B.offset_x=1e-4")
    assert shown.returncode == 0
    assert "kg m^2" in shown.stdout and "[tdb.B]" in shown.stdout
    assert "0.0001" in shown.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text(ISSUE_FILE.replace("me = 1.2e-4", "me = -1e-4"))
    for args in (("simulate", "--rotor", str(bad), "--duration", "0.001"),
                 ("simulate", "--rotor", "nothing-here", "--duration", "0.001"),
                 ("simulate", "--rotor", "flywheel", "--set", "tdb.Z.Kc=1", "--duration", "0.01"),
                 ("rotor", "show", str(bad))):
        proc = command(*args)
        assert proc.returncode == 2, (args, proc.stderr)
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr


# --- the paper's rotor on the engine ------------------------------------------------------------
FREE_ROTOR = dict(Cs=0.0, Cd=0.0, Cs_psi=0.0, Cd_psi=0.0, Td=0.0, g=0.0)


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_coupled_unbalance_conserves_the_rotors_angular_momentum_and_energy(solver):
    """D8, ``unbalance = coupled``: the paper's rotor with no damping, no load torque and no
    gravity, its spins free, in its first 4 ms (before any contact). Every force left is
    internal (the shaft's springs, between disk and journal), so the angular momentum about
    the bearing's centre, Md (r_c x v_c) + Jd psi_d' + Ms (r_s x v_s) + Js psi_s' with r_c =
    the disk's centre plus ed (cos psi_d, sin psi_d) its centre of mass, and the mechanical
    energy hold. The paper's one-way form keeps psi_d' from answering the unbalance, so its
    angular momentum drifts (1.3e-6 of it here) and the unbalance does work."""
    drift = {}
    for form in ("coupled", "paper"):
        p = rd.Params(**FREE_ROTOR, unbalance=form, psi0=0.3)
        r = rd.simulate(p, control="none", duration=4e-3, record_every=10, solver=solver,
                        rrd=False)
        assert r.metrics["first_contact_s"] is None
        wd = r["psi_d_dot"]
        c, s = np.cos(r["psi_d"]), np.sin(r["psi_d"])
        xc, yc = r["Xd"] + p.ed * c, r["Yd"] + p.ed * s
        vxc, vyc = r["Xd_dot"] - p.ed * wd * s, r["Yd_dot"] + p.ed * wd * c
        momentum = (p.Md * (xc * vyc - yc * vxc) + p.Jd * wd + p.Js * r["psi_s_dot"]
                    + p.Ms * (r["Xs"] * r["Ys_dot"] - r["Ys"] * r["Xs_dot"]))
        energy = energy_rows(r, r.records).sum(axis=1)
        drift[form] = (float(np.max(np.abs(momentum / momentum[0] - 1.0))),
                       float(np.max(np.abs(energy / energy[0] - 1.0))))
    assert drift["coupled"][0] < 1e-12 and drift["coupled"][1] < 1e-12, drift
    assert drift["paper"][0] > 1e-7, drift


def test_the_coupled_form_is_taken_only_where_it_is_exact():
    """The coupled form's conditions (one unbalance, no gyroscopics, an isotropic point): the
    paper's rotor meets them; the flywheel (gyroscopic, two unbalances) would not, were its
    parameters to ask for it (its rotor file refuses the paper's key ``unbalance`` first)."""
    import dataclasses

    from rotordrop.rotors.structure import check_coupled, paper_structure
    check_coupled(paper_structure(rd.Params(unbalance="coupled")))
    s = build(Rotor.load("flywheel"), rd.Params())
    with pytest.raises(rd.ParameterError, match="unbalance='coupled' is not allowed with this"):
        check_coupled(dataclasses.replace(s, params=s.params.replace(unbalance="coupled")))


def test_the_coupled_unbalance_conserves_energy_through_contact():
    """D8: with the coupled form the unbalance does no external work, and the energy audit of
    a drop through its impacts (velocity damping, 40 N, 0.1 s) closes to 1e-6 of the energy
    that flowed, as the paper's form's does with the unbalance's work booked."""
    for form in ("coupled", "paper"):
        m = rd.simulate(rd.Params(unbalance=form), control="velocity", force=40.0,
                        duration=0.1, record_every=100, rrd=False).metrics
        assert m["max_radial_force_N"] > 0.0
        assert abs(m["energy"]["relative_residual"]) < 1e-6, (form, m["energy"])
        unbalance = m["energy"]["external_work_J"]["unbalance_J"]
        assert (unbalance == 0.0) if form == "coupled" else abs(unbalance) > 1e-6, unbalance


def test_the_paper_rotor_on_the_engine_answers_to_the_bare_names():
    """The paper's rotor on the engine: its stations' arrays by the 11-DOF layout's names are
    the engine's arrays of station A; a rotor of two stations has no bare names."""
    r = rd.simulate(control="velocity", force=40.0, duration=0.01, rrd=False)
    for bare, name in (("N", "tdb.A.N"), ("F_mu", "tdb.A.F_mu"), ("Xb", "tdb.A.Xb"),
                       ("psi_b_dot", "tdb.A.psi_b_dot"), ("fx", "amb.A.fx"),
                       ("i_y", "amb.A.i_y"), ("contact_angle", "tdb.A.contact_angle"),
                       ("amb_force", "amb.A.amb_force")):
        assert np.array_equal(r[bare], r[name]), bare
    assert np.array_equal(r["Xs"], r["tdb.A.X"])
    two = rd.simulate(rotor="flywheel", control="velocity", force=40.0, duration=1e-4,
                      rrd=False)
    with pytest.raises(KeyError, match="no array 'N'"):
        two["N"]


def test_the_adaptive_rows_hold_the_stations_of_their_own_state_without_the_stick_treatment():
    """Each row the engine's adaptive solver records (but the closing one) holds the stations'
    auxiliary values of its own interpolated state, to the bit, as the reference path's series
    computes them with no stick treatment: the forces without the accelerations, as the 11-DOF
    solver records its rows. The drop rolls in backward whirl, so rows in the stick zone, where
    the treatment would change F_mu, are among them."""
    p = rd.Params()
    r = rd.simulate(p, control="none", duration=0.2, solver="adaptive",
                    rrd=False)
    s = r.structure()
    lay = Layout.of(s)
    qf, qi, qs = prepare(s, "none", 0.0)   # stick_tau = 0: no stick treatment
    rows = r.records[:-1]
    stations = lay.nt + lay.na
    series = np.zeros((len(rows), stations, K.NAUX))
    K.structure_auxiliary_series(np.ascontiguousarray(rows[:, 0]),
                                 np.ascontiguousarray(rows[:, 1:1 + lay.ny].T), qf, qi, qs,
                                 np.inf, series)
    recorded = np.ascontiguousarray(rows[:, 1 + lay.ny:]).reshape(len(rows), stations, K.NAUX)
    sticking = (recorded[:, 0, K.A_N] > 0.0) & (np.abs(recorded[:, 0, K.A_SLIP]) < p.v_eps)
    assert sticking.sum() > 100, "the drop must roll"
    assert recorded.tobytes() == series.tobytes()


def test_the_stick_treatment_solves_two_stations_that_stick_together():
    """The flywheel's two stations share its rigid body and its spin. Where both roll in the
    stick zone, the treatment's friction forces meet its implicit condition at both at once,
    F_i - F0_i = tau k_i du_i/dt with du/dt the slips' accelerations under the new forces: the
    slips read here from the right-hand side's own accelerations (``dy``), the change of F_i
    from its ring's rotation (Jb wb'' = Rb F_mu - ..., all else unchanged). To 5 %: the
    treatment's mobility leaves out the gyroscopic moment W' G q that the friction's torque on
    the spin shifts (1-2.5 % here; on the paper's rotor the condition holds to 1e-12).
    Corrected each alone, the two stations would miss it by the other's push, tau k_i W_ij F_j
    with tau k about 10 kg and W_ij about 0.23 / kg: by more than the whole correction (this
    drop then stalled at 1e-7 s steps)."""
    tau = 1e-5
    r = rd.simulate(rotor="flywheel", control="none", duration=0.2, solver="adaptive",
                    stick_tau=tau, rrd=False)
    s = r.structure()
    lay = Layout.of(s)
    stations = lay.nt + lay.na
    aux = r.records[:-1, 1 + lay.ny:].reshape(-1, stations, K.NAUX)
    veps = np.array([station.params.v_eps for station in s.tdb])
    both = np.flatnonzero(np.all((aux[:, :lay.nt, K.A_N] > 0.0)
                                 & (np.abs(aux[:, :lay.nt, K.A_SLIP]) < veps), axis=1))
    assert len(both) > 100, "the drop must roll at both stations"
    law = int(law_at(0.0, prepare(s, "none", 0.0)[2][stations], np.inf))
    n, ov = lay.n, lay.npos
    worst = 0.0
    for row in both[:: max(1, len(both) // 25)]:
        t, y = r.records[row, 0], np.ascontiguousarray(r.records[row, 1:1 + lay.ny])
        dy = {}
        for stick in (0.0, tau):
            qf, qi, qs = prepare(s, "none", 0.0, stick_tau=stick)
            dy[stick] = K.structure_rhs_ode(t, y, qf, qi, qs, law)
        a = aux[row]
        for i, station in enumerate(s.tdb):
            p = station.params
            b = lay.ring + K.NRING * i
            nx, ny = a[i, K.A_NX], a[i, K.A_NY]
            tx, ty = -ny, nx
            point = station.rows @ y[ov:ov + n] - y[ov + b:ov + b + 2]
            r_gap = math.hypot(*(station.rows @ y[:n] - y[b:b + 2]))
            acc = station.rows @ dy[tau][ov:ov + n] - dy[tau][ov + b:ov + b + 2]
            udot = (tx * acc[0] + ty * acc[1] + p.Rs * dy[tau][ov + n + station.spin]
                    - p.Rb * dy[tau][ov + b + K.RG_PB]
                    - a[i, K.A_DDOT] * (tx * point[0] + ty * point[1]) / r_gap)
            change = p.Jb / p.Rb * (dy[tau][ov + b + K.RG_PB] - dy[0.0][ov + b + K.RG_PB])
            slope = float(K.friction_slope(a[i, K.A_SLIP], qs[i])) * a[i, K.A_N]
            expected = tau * slope * udot
            assert abs(a[i, K.A_FMU] + change) < p.mu_s * a[i, K.A_N], "not clamped"
            worst = max(worst, abs(change - expected) / max(abs(change), 1e-3 * p.mu_s
                                                             * a[i, K.A_N]))
    assert worst < 0.05


@pytest.mark.parametrize("pattern", [K.PATTERN_PAPER, K.PATTERN_GENERAL])
def test_the_torsion_spring_acts_on_the_twist_alone_at_any_spin_angle(pattern):
    """The paper rotor's torsion spring Ks_psi between psi_d and psi_s, far along a drop (both
    angles near 4096 rad) as at the start: its energy 1/2 Ks_psi (psi_d - psi_s)^2 and its
    torque Ks_psi (psi_d - psi_s), to the rounding of the twist. The twist 2^-20 rad is exact
    at both angles, so the accelerations agree to the bit; a quadratic form of the angles
    (1/2 p^T Kp p) cancels terms of 1/2 Ks_psi psi^2 and misses the energy by far more than it
    is. Both the straight-line code and the dense loops."""
    p = rd.Params(g=0.0, ed=0.0)
    s = rd.rotors.structure.paper_structure(p)
    qf, qi, qs = prepare(s, "none", 0.0)
    qi = qi.copy()
    qi[K.SI_PATTERN] = pattern
    lay = Layout.of(s)
    twist = 2.0 ** -20
    ow = lay.npos + lay.n

    def state(psi_s, psi_d):
        y = initial_state(s)
        y[lay.n:lay.n + 2] = (psi_d, psi_s)
        return y

    energies, accelerations = [], []
    for y in (state(0.0, twist), state(4096.0, 4096.0 + twist), state(0.0, 0.0)):
        out = np.zeros(K.NSE)
        K.structure_energy_terms(y, qf, qi, qs, out)
        energies.append(out[K.SE_TORSION])
        accelerations.append(K.structure_rhs_ode(0.0, y, qf, qi, qs, K.LAW_OFF)[ow:ow + 2])
    for energy in energies[:2]:
        assert energy == pytest.approx(0.5 * p.Ks_psi * twist ** 2, rel=1e-12)
    assert energies[2] == 0.0
    assert accelerations[0].tobytes() == accelerations[1].tobytes()
    torque = accelerations[0] - accelerations[2]  # the spring's alone: J p'' = -Kp p
    assert torque * (p.Jd, p.Js) == pytest.approx((-p.Ks_psi * twist, p.Ks_psi * twist),
                                                  rel=1e-9)


# --- physics of the rigid rotor ---------------------------------------------------------------------
def test_the_symmetric_rigid_rotor_never_tilts_and_its_stations_agree():
    r = rd.simulate(rotor="rigid-symmetric", control="none", duration=0.2, record_every=100,
                    rrd=False)
    m = r.metrics
    assert m["max_tilt_rad"] == 0.0
    a, b = m["stations"]["A"], m["stations"]["B"]
    assert a == b  # bit for bit: mirror-image stations cancel exactly (no fused multiply-add)
    assert np.array_equal(r["tdb.A.N"], r["tdb.B.N"])


def test_a_misaligned_housing_is_touched_after_a_free_fall_to_its_own_gap():
    """The symmetric rotor without unbalance, its B housing raised by d: it falls freely in
    translation, against its damping Cd to ground, until B's ring meets it, where
    (g / k) (t - (1 - exp(-k t)) / k) = c - d with k = Cd / M (sqrt(2 (c - d) / g) without
    damping); A waits longer."""
    from scipy.optimize import brentq
    d = 1e-4
    r = rd.simulate({"tdb.B.offset_x": -d, "rotor.unbalance_scale": 0.0},
                    rotor="rigid-symmetric", control="none", duration=0.01, record_every=1,
                    rrd=False)
    c, g = rd.Params().clearance, rd.Params().g
    k = 2.0 / 11.2  # the shipped rotor's Cd / M
    fall = brentq(lambda t: g / k * (t - (1 - math.exp(-k * t)) / k) - (c - d), 1e-4, 0.1,
                  xtol=1e-14)
    assert fall == pytest.approx(math.sqrt(2 * (c - d) / g), rel=2e-4)
    first_b = r.metrics["stations"]["B"]["first_contact_s"]
    assert first_b == pytest.approx(fall, rel=1e-6)
    first_a = r.metrics["stations"]["A"]["first_contact_s"]
    assert first_a is None or first_a > first_b
    # the ring and housing start on their seat, at rest
    assert r["tdb.B.Xb"][0] == -d and r["tdb.B.Xh"][0] == -d


def test_the_free_rotor_nutates_forward_at_jp_w_over_jt():
    n = rotor_checks.nutation(duration=0.01)
    assert n["contact_N"] == 0.0
    assert n["forward"]
    assert n["measured_rad_s"] == pytest.approx(n["expected_rad_s"], rel=1e-6)


def test_modes_of_the_levitated_symmetric_rotor_are_the_closed_forms():
    result = rotor_checks.modes_closed_form(speeds=[0.0, 700.0, 2000.0])
    assert result["worst_relative_error"] < 1e-3
    kinds = {(r["kind"], r["whirl"]) for r in result["rows"]}
    assert kinds == {("cylindrical", "forward"), ("cylindrical", "backward"),
                     ("conical", "forward"), ("conical", "backward")}


def test_the_modes_command_writes_the_campbell_table(tmp_path):
    proc = command("modes", "--rotor", "flywheel", "--speeds", "0:2000:5", "--out",
                   str(tmp_path / "m"))
    assert proc.returncode == 0, proc.stderr
    with open(tmp_path / "m" / "campbell.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0])[:6] == ["speed_rad_s", "mode", "frequency_hz", "damping_ratio",
                                 "whirl", "kind"]
    assert sorted({float(r["speed_rad_s"]) for r in rows}) == [0, 500, 1000, 1500, 2000]
    assert {r["whirl"] for r in rows} <= {"forward", "backward"}
    assert (tmp_path / "m" / "campbell.svg").stat().st_size > 1000
    bad = command("modes", "--rotor", "flywheel", "--speeds", "2000:0:5")
    assert bad.returncode == 2 and "--speeds" in bad.stderr


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_energy_audit_closes_for_the_flywheel(solver):
    r = rd.simulate(rotor="flywheel", control="whirl", force=40.0, duration=0.1, rrd=False,
                    solver=solver)
    energy = r.metrics["energy"]
    assert abs(energy["relative_residual"]) < 1e-6
    # every element books what it took: gyroscopic forces do no work, the spin-rate term does
    assert "spin_rate_J" in energy["external_work_J"]
    assert energy["dissipated_J"]["tdb.B.sliding_friction_J"] > 0


def test_the_json_keeps_its_keys_for_the_worst_station_and_gains_the_stations():
    m = rd.simulate(rotor="flywheel", control="velocity", force=40.0, duration=0.1,
                    rrd=False, solver="adaptive").metrics
    assert set(m["stations"]) == {"A", "B"}
    worst = m["stations"][m["worst_station"]]
    for key in ("max_radial_force_N", "mean_radial_force_N", "first_contact_s",
                "contact_fraction", "backward_whirl_revolutions", "response_form",
                "backward_whirl_s"):
        assert m[key] == worst[key]
        assert all(key in s for s in m["stations"].values())
    assert m["max_tilt_rad"] > 0 and m["rotor"] == "flywheel"
    json.dumps(m)


def test_rk4_and_dop853_agree_on_the_engine(tmp_path):
    from rotordrop.reference import solve_reference
    r = rd.simulate(rotor="flywheel", control="velocity", force=40.0, duration=0.012,
                    record_every=1, rrd=False)
    ref = solve_reference(rotor="flywheel", control="velocity", force=40.0, duration=0.012)
    assert ref.status == 0
    y = ref.sol(r.time)
    for station in ref.structure.tdb:
        x = station.rows[0] @ y[:4]
        assert np.max(np.abs(r[f"tdb.{station.name}.X"] - x)) < 1e-3 * station.params.clearance


# --- Newton for a rigid body, against the engine's assembly ---------------------------------------
@st.composite
def rigid_rotors(draw):
    """A random rigid rotor: mass, inertias, one to three touch-down bearings and zero to two
    AMBs anywhere along the axis, up to three unbalances."""
    m = draw(st.floats(2.0, 50.0))
    jp = draw(st.floats(1e-3, 0.5))
    data = {"rotor": {"kind": "rigid", "M": m, "Jp": jp,
                      "Jt": draw(st.floats(max(1e-3, jp / 2), 0.5)),
                      "omega0": draw(st.floats(0.0, 1500.0)),
                      "Cd": draw(st.floats(0.0, 10.0))},
            "unbalance": [{"me": draw(st.floats(0.0, 3e-4)), "z": draw(st.floats(-0.2, 0.2)),
                           "phase": draw(st.floats(0.0, 6.3))}
                          for _ in range(draw(st.integers(0, 3)))],
            "tdb": {name: {"z": draw(st.floats(-0.3, 0.3))}
                    for name in "ABC"[:draw(st.integers(1, 3))]},
            "amb": {name: {"z": draw(st.floats(-0.3, 0.3))}
                    for name in "AB"[:draw(st.integers(0, 2))]}}
    return Rotor.from_dict(data, name="drawn")


@st.composite
def supported_rigid_rotors(draw):
    """A random rigid rotor that its touch-down bearings can carry: as :func:`rigid_rotors`,
    but with two or three touch-down bearings, the centre of mass between the outer two."""
    rotor = draw(rigid_rotors())
    data = rotor.to_dict()
    data["tdb"] = {"A": {"z": draw(st.floats(-0.3, -0.03))},
                   "B": {"z": draw(st.floats(0.03, 0.3))}}
    if draw(st.booleans()):
        data["tdb"]["C"] = {"z": draw(st.floats(-0.3, 0.3))}
    return Rotor.from_dict(data, name="drawn")


@given(rigid_rotors(), st.integers(0, 2**32 - 1), st.sampled_from(["none", "velocity", "pd"]))
@settings(max_examples=25)
def test_momentum_balance_of_the_rigid_body(rotor, seed, control):
    """At any state: M a_cm = weight + every station's force + the unbalances' + damping, and
    Jt a'' + Jp W b' + Jp W' b = the sum of the moments z f_X (MODEL's rigid rotor)."""
    if not rotor.amb:
        control = "none"
    p = rd.Params()
    s = build(rotor, p)
    qf, qi, qs = prepare(s, control, 40.0)
    lay = Layout.of(s)
    rng = np.random.default_rng(seed)
    y = initial_state(s)
    c = p.clearance
    y[:4] = rng.uniform(-1, 1, 4) * [c, c, c / 0.3, c / 0.3] * 1.02
    y[lay.npos:lay.npos + 4] = rng.uniform(-0.05, 0.05, 4)
    y[4] = rng.uniform(0, 6.3)
    for i in range(lay.nt):
        b = lay.ring + K.NRING * i
        y[b:b + 5] = rng.uniform(-1e-6, 1e-6, 5)
        y[lay.npos + b:lay.npos + b + 5] = rng.uniform(-0.01, 0.01, 5) * [1, 1, 100, 1, 1]
    dy = K.structure_rhs_ode(0.0, y, qf, qi, qs, K.CONTROL_VELOCITY if control == "velocity"
                             else K.CONTROL_PD if control == "pd" else K.CONTROL_NONE)
    aux = np.empty((1, lay.nt + lay.na, K.NAUX))
    law = {"none": K.CONTROL_NONE, "velocity": K.CONTROL_VELOCITY, "pd": K.CONTROL_PD}[control]
    qs2 = qs.copy()
    qs2[-1, K.Q_CONTROL] = law
    K.structure_auxiliary_series(np.zeros(1), np.ascontiguousarray(y[:, None]), qf, qi, qs2,
                                 np.inf, aux)
    aux = aux[0]
    mass, jp, jt = (rotor.values[k] for k in ("M", "Jp", "Jt"))
    cd = rotor.value("Cd", p)
    w, w_dot = y[lay.npos + 4], dy[lay.npos + 4]
    fx = mass * p.g - cd * y[lay.npos]
    fy = -cd * y[lay.npos + 1]
    mx = my = 0.0
    scale = mass * p.g
    for i, (name, entry) in enumerate(rotor.tdb.items()):
        n, f_mu, nx, ny = (aux[i, k] for k in (K.A_N, K.A_FMU, K.A_NX, K.A_NY))
        gx, gy = -n * nx + f_mu * ny, -n * ny - f_mu * nx
        fx, fy, mx, my = fx + gx, fy + gy, mx + entry["z"] * gx, my + entry["z"] * gy
        scale += abs(n) + abs(f_mu)
    for a, (name, entry) in enumerate(rotor.amb.items()):
        gx, gy = aux[lay.nt + a, K.A_FX], aux[lay.nt + a, K.A_FY]
        fx, fy, mx, my = fx + gx, fy + gy, mx + entry["z"] * gx, my + entry["z"] * gy
        scale += abs(gx) + abs(gy)
    for u in rotor.unbalances:
        angle = y[4] + u["phase"]
        gx = u["me"] * (w * w * math.cos(angle) + w_dot * math.sin(angle))
        gy = u["me"] * (w * w * math.sin(angle) - w_dot * math.cos(angle))
        fx, fy, mx, my = fx + gx, fy + gy, mx + u["z"] * gx, my + u["z"] * gy
        scale += abs(gx) + abs(gy)
    acc = dy[lay.npos:lay.npos + 4]
    assert mass * acc[0] == pytest.approx(fx, abs=1e-9 * scale)
    assert mass * acc[1] == pytest.approx(fy, abs=1e-9 * scale)
    b_rate, a_rate = y[lay.npos + 3], y[lay.npos + 2]
    moment_scale = scale * 0.3 + jp * abs(w) * (abs(a_rate) + abs(b_rate))
    assert jt * acc[2] + jp * w * b_rate + jp * w_dot * y[3] == pytest.approx(
        mx, abs=1e-9 * moment_scale)
    assert jt * acc[3] - jp * w * a_rate - jp * w_dot * y[2] == pytest.approx(
        my, abs=1e-9 * moment_scale)


# hypothesis shrank a rotor of Jp / Jt = 12 levered 0.25 m beyond two bearings 31 mm apart to
# a divergence; such a body cannot exist (Jp <= 2 Jt, now refused). At the thin disk's limit
# Jp = 2 Jt the levered rotor runs:
LEVERED = {"rotor": {"kind": "rigid", "M": 31.0, "Jp": 0.375, "Jt": 0.1875, "omega0": 662.0,
                     "Cd": 0.0}, "tdb": {"A": {"z": 0.25}, "B": {"z": 0.28125}}}


# hypothesis found a light rotor (2 kg, no Cd, barely spinning) bouncing on both bearings whose
# adaptive audit missed 1.97e-5 J of a 12.6 mJ budget (1.6e-3): the error control's atol
# (1e-10 m) admits about N atol of contact energy a step, whatever the rotor's mass; at
# rtol 1e-11, atol 1e-14 the same drop closes to 3.4e-9 J
LIGHT = {"rotor": {"kind": "rigid", "M": 2.0, "Jp": 0.001953125, "Jt": 0.001, "omega0": 1.0,
                   "Cd": 0.0}, "tdb": {"A": {"z": -0.25}, "B": {"z": 0.25}}}


@given(supported_rigid_rotors(), st.sampled_from(["none", "velocity", "whirl"]))
@settings(max_examples=12)
@example(Rotor.load("flywheel"), "whirl")
@example(Rotor.from_dict(LEVERED, name="levered"), "none")
@example(Rotor.from_dict(LIGHT, name="light"), "none")
def test_any_rotor_file_that_validates_runs_and_stays_within_its_energy(rotor, control):
    if not rotor.amb:
        control = "none"
    r = rd.simulate(rotor=rotor, control=control, force=40.0, duration=0.02, rrd=False,
                    solver="adaptive")
    m = r.metrics
    assert m["status"] == "ok", m["status_message"]
    energy = m["energy"]
    kinetic = sum(v for k, v in energy["initial_J"].items() if k.startswith("kinetic"))
    weight = rotor.values["M"] * rd.Params().g
    budget = energy["flow_J"] + kinetic + weight * 2 * rd.Params().clearance
    # the paper's property bound (test_properties.residual_bound), and what the adaptive
    # solver's error control admits: a displacement error of atol a step under the largest
    # contact force, which a light rotor's small budget does not cover
    admitted = m["steps"] * m["max_radial_force_N"] * m["atol"]
    assert abs(energy["residual_J"]) <= 1e-3 * budget + admitted
    # no station penetrates deeper than all the energy that entered could press it
    work_in = sum(max(0.0, v) for v in energy["external_work_J"].values())
    e_in = kinetic + weight * 2 * rd.Params().clearance + work_in
    assert m["max_penetration_m"] <= math.sqrt(2 * e_in / rd.Params().Kc)


# --- studies and outputs on another rotor -----------------------------------------------------------
def test_a_sweep_runs_on_a_rotor_key_and_the_cache_keys_on_the_rotor(tmp_path):
    grid = [("tdb.B.offset_x", [0.0, -5e-5])]
    first = rd.sweep(controls=("velocity",), grid=grid, duration=0.02, rotor="flywheel",
                     out=tmp_path / "s", rrd=False, workers=1, solver="adaptive")
    assert first["cases_run"] == 2 and first["rotor"] == "flywheel"
    rows = first["rows"]
    assert [row["tdb.B.offset_x"] for row in rows] == [0.0, -5e-5]
    assert rows[0]["max_radial_force_N"] != rows[1]["max_radial_force_N"]
    again = rd.sweep(controls=("velocity",), grid=grid, duration=0.02, rotor="flywheel",
                     out=tmp_path / "s", rrd=False, workers=1, solver="adaptive")
    assert again["cases_run"] == 0
    # the same names, another rotor's content: new cases
    other = Rotor.load("flywheel").replace({"rotor.Jt": 0.04})
    changed = rd.sweep(controls=("velocity",), grid=grid, duration=0.02, rotor=other,
                       out=tmp_path / "s", rrd=False, workers=1, solver="adaptive")
    assert changed["cases_run"] == 2
    with pytest.raises(rd.ParameterError, match="tdb.Q"):
        rd.sweep(grid=[("tdb.Q.Kc", [1e9])], rotor="flywheel", out=tmp_path / "t", rrd=False)


def test_a_recording_of_a_two_plane_rotor_has_an_orbit_per_station_and_the_axis(tmp_path):
    from rerun.chunk import RrdReader
    path = tmp_path / "fw.rrd"
    r = rd.simulate(rotor="flywheel", control="whirl", force=40.0, duration=0.05, rrd=path,
                    solver="adaptive")
    assert r.status == "ok"
    entities = {c.entity_path for c in RrdReader(str(path)).stream()}
    for entity in ("/orbit/A/journal", "/orbit/B/journal", "/orbit/A/clearance", "/force/A",
                   "/force/B", "/force/amb/A", "/tilt", "/axis/line", "/energy/residual"):
        assert entity in entities
    assert (tmp_path / "rotordrop-flywheel.rbl").exists()


def test_probabilities_over_a_rotor_s_own_phase(tmp_path):
    result = rd.sweep(controls=("whirl",), grid=[("force", [40.0])], duration=0.02,
                      rotor="flywheel", samples=3, seed=7,
                      vary={"rotor.psi0": "uniform:0:6.283185"}, out=tmp_path / "p",
                      rrd=False, workers=1, solver="adaptive")
    rows = result["rows"]
    assert len(rows) == 3 and len({row["rotor.psi0"] for row in rows}) == 3
    assert result["probability"][0]["samples"] == 3
    with pytest.raises(rd.ParameterError, match="psi0"):
        rd.sweep(grid=[("force", [40.0])], rotor="flywheel", samples=2,
                 vary={"psi0": "uniform:0:1"}, out=tmp_path / "q", rrd=False)


def test_recontrol_maps_on_a_rotor_scale_its_unbalances(tmp_path):
    study = rd.recontrol(out=tmp_path / "r", rotor="flywheel", strategies=("pd",),
                         capacities=(150.0,), outages=(0.0,), unbalances=(0.0, 1.0),
                         unbalance_outage_s=0.0, duration=0.25, solver="adaptive", workers=1)
    unbalance = [r for r in study["rows"] if r["map"] == "unbalance"]
    assert [r["unbalance_scale"] for r in unbalance] == [0.0, 1.0]
    assert all(r["ed_m"] is None for r in unbalance)
    assert study["plan"]["rotor"] == "flywheel"
    # the 150 N planes hold the balanced flywheel: no contact, no current clipped
    held = next(r for r in unbalance if r["unbalance_scale"] == 0.0)
    assert held["max_radial_force_N"] <= 0.0 and held["amb_saturated_fraction"] == 0.0
    with open(tmp_path / "r" / "recontrol.csv") as handle:
        assert "unbalance_scale" in handle.readline()


def test_a_result_of_any_rotor_saves_and_loads_exactly(tmp_path):
    r = rd.simulate(rotor="flywheel", control="whirl", force=40.0, duration=0.03,
                    rrd=False, solver="adaptive")
    r.save(tmp_path / "fw.npz")
    back = rd.Result.load(tmp_path / "fw.npz")
    assert np.array_equal(back.records, r.records) and back.names == r.names
    assert back.rotor == r.rotor and back.engine == "structure"
    assert all(np.array_equal(back.station_impacts[k], v) for k, v in r.station_impacts.items())
    assert np.array_equal(back["tdb.B.X"], r["tdb.B.X"])
