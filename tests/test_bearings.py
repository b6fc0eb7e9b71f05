"""The touch-down bearing as a ball set (rotordrop.bearings): Hertz's solution against its closed
form, the shipped bearings against the numbers their source publishes, the load distribution's
properties, and ``rotordrop bearing show``. The comparisons with an independent evaluation of the
elliptic-integral solution, with Hamrock and Brewe's fits and with Stribeck's 4.37 are the check
``hertz_ball_set`` of ``nox -s verify``."""

import dataclasses
import json
import math
import subprocess
import sys

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rotordrop.bearings.ballset import BallSet
from rotordrop.bearings.catalogue import bearing_show, load_bearing, names, similar
from rotordrop.bearings.hertz import point_contact
from rotordrop.errors import ParameterError

STEEL_E_STAR = 2.08e11 / (2.0 * (1.0 - 0.3 ** 2))


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


def test_a_sphere_on_a_plane_is_hertz_closed_form():
    """Rx = Ry = R: P = (4/3) E* sqrt(R) delta^1.5 and a^3 = 3 P R / (4 E*) (Johnson, 4.22)."""
    for radius in (1e-3, 5e-3, 0.02):
        c = point_contact(radius, radius, STEEL_E_STAR)
        assert c.stiffness == pytest.approx(4.0 / 3.0 * STEEL_E_STAR * math.sqrt(radius),
                                            rel=1e-12)
        assert c.a ** 3 == pytest.approx(3.0 * radius / (4.0 * STEEL_E_STAR), rel=1e-12)
        assert c.a == c.b
        # the largest pressure is 3/2 the mean: p0 = 3 P / (2 pi a^2)
        assert c.max_pressure(100.0) == pytest.approx(
            3.0 * 100.0 / (2.0 * math.pi * (c.a * 100.0 ** (1 / 3)) ** 2), rel=1e-12)


def test_a_contact_nearly_circular_joins_the_circle_continuously():
    """Near Ry = Rx the eccentricity comes from the series B/A = 1 + 3 m / 4, beyond it from
    the root (where K - E cancels to ~1e-9 of itself); the constant is continuous across the
    seam to that."""
    below = point_contact(1e-3, 1e-3 * (1 + 0.99e-7), STEEL_E_STAR).stiffness
    above = point_contact(1e-3, 1e-3 * (1 + 1.01e-7), STEEL_E_STAR).stiffness
    assert above == pytest.approx(below, rel=1e-8)


@pytest.mark.parametrize("name", names())
def test_the_shipped_ball_sets_give_the_defect_frequencies_their_source_publishes(name):
    """The CWRU Bearing Data Center publishes each bearing's defect frequencies per shaft
    revolution: with a still outer ring, BPFO = Z (1 - gamma) / 2, BPFI = Z (1 + gamma) / 2,
    FTF = (1 - gamma) / 2 from the catalogue's Z, Dw and dm."""
    b, provenance = load_bearing(name)
    published = provenance["published"]
    revolution = 2.0 * math.pi  # a shaft turning once a second
    assert b.ball_pass_frequency(revolution) == pytest.approx(published["bpfo"], abs=2e-4)
    assert b.Z * (1.0 + b.gamma) / 2.0 == pytest.approx(published["bpfi"], abs=2e-4)
    assert b.cage_rate(revolution) / revolution == pytest.approx(published["ftf"], abs=2e-4)
    assert b.Z == round(published["bpfo"] + published["bpfi"])


@st.composite
def ball_sets(draw):
    """Any geometry that validates: Z balls of Dw on dm that fit the pitch circle, grooves
    fi, fo > 0.5, a clearance Pd >= 0."""
    dm = draw(st.floats(0.01, 0.5))
    z = draw(st.integers(3, 40))
    dw = draw(st.floats(0.02, 0.9)) * min(dm, math.pi * dm / z)
    return BallSet(Z=z, Dw=dw, dm=dm, alpha0=draw(st.floats(0.0, 0.7)),
                   fi=draw(st.floats(0.501, 0.6)), fo=draw(st.floats(0.501, 0.6)),
                   Pd=draw(st.floats(0.0, 1e-4)))


@settings(max_examples=40, deadline=None)
@given(ball_sets(), st.floats(1.0, 1e5))
@example(BallSet(Z=3, Dw=0.001, dm=0.3, fi=0.501, fo=0.6), 1.0)
# shrunk: a clearance so large that one ball alone carries a small load (the bracket's edge)
@example(BallSet(Z=3, Dw=0.001, dm=0.01, fi=0.5625, fo=0.53125, Pd=9.878107559861243e-05),
         2.507026217349613)
def test_any_valid_geometry_is_stiff_and_deflects_as_load_to_two_thirds(b, load):
    """K_ball > 0, and at Pd = 0 Q = K delta^1.5 makes the deflection grow as load^(2/3):
    eight times the load, four times the deflection. With a clearance the deflection is
    larger than half of it, and the static load's stiffness is dF/d(deflection)."""
    assert b.K_inner > 0.0 and b.K_outer > 0.0 and b.K_ball > 0.0
    assert b.K_ball < min(b.K_inner, b.K_outer)  # two contacts in series
    tight = dataclasses.replace(b, Pd=0.0)
    one = tight.under_load(load)["deflection_m"]
    assert tight.under_load(8.0 * load)["deflection_m"] == pytest.approx(4.0 * one, rel=1e-9)
    state = b.under_load(load)
    assert state["deflection_m"] > 0.5 * b.Pd
    assert b.radial_force(state["deflection_m"]) == pytest.approx(load, rel=1e-9)
    step = 1e-6 * state["deflection_m"]
    slope = (b.radial_force(state["deflection_m"] + step)
             - b.radial_force(state["deflection_m"] - step)) / (2.0 * step)
    assert state["stiffness_N_per_m"] == pytest.approx(slope, rel=1e-4)
    assert state["max_ball_load_N"] >= load / b.Z


def test_the_static_rating_is_the_load_that_presses_the_worst_contact_to_4200_mpa():
    """ISO 76's definition: at C0 the most heavily loaded ball carries 5 C0 / Z and its worse
    contact's largest pressure is 4200 MPa."""
    b, _ = load_bearing("6205")
    ball = 5.0 * b.static_rating() / b.Z
    pressures = [c.max_pressure(ball) for c in (b.inner_contact(), b.outer_contact())]
    assert max(pressures) == pytest.approx(4.2e9, rel=1e-12)


def test_the_dynamic_ratings_two_branches_meet_at_one_inch_balls():
    """ISO 281's C_r switches from Dw^1.8 to 3.647 Dw^1.4 at Dw = 25.4 mm: 25.4^0.4 = 3.647."""
    small = BallSet(Z=9, Dw=0.0254 * (1 - 1e-9), dm=0.127)
    large = BallSet(Z=9, Dw=0.0254 * (1 + 1e-9), dm=0.127)
    assert large.dynamic_rating() == pytest.approx(small.dynamic_rating(), rel=1e-4)
    assert math.isnan(BallSet(Z=9, Dw=0.001, dm=0.2).dynamic_rating())  # gamma 0.005


def test_show_writes_the_issue_keys(tmp_path):
    out = tmp_path / "b.json"
    proc = run("bearing", "show", "6205", "--load", "1000", "--set", "Pd=0",
               "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for key in ("K_inner", "K_outer", "K_ball", "deflection_m", "stiffness_N_per_m",
                "max_ball_load_N", "C_N", "C0_N"):
        assert key in data and data[key] > 0.0, key
    assert data["geometry"]["Pd"] == 0.0 and data["geometry"]["Z"] == 9
    assert "K_ball" in proc.stdout and "deflection_m" in proc.stdout
    # the API answers the same, the same keys given as numbers
    api = bearing_show("6205", set={"Pd": 0.0}, load=1000.0)
    assert api["deflection_m"] == data["deflection_m"] and api["K_ball"] == data["K_ball"]


def test_a_bearing_file_starts_from_a_shipped_one_and_its_keys_win(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('bearing = "6205"\ndesignation = "ours"\nZ = 10\n')
    b, provenance = load_bearing(str(path))
    shipped, _ = load_bearing("6205")
    assert b.Z == 10 and b.Dw == shipped.Dw and provenance["designation"] == "ours"
    with pytest.raises(ParameterError, match="gives no Dw"):
        path.write_text("Z = 9\ndm = 0.04\n")
        load_bearing(str(path))


@pytest.mark.parametrize("args, words", [
    (("--set", "Z=2"), "Z=2"),
    (("--set", "Z=9.5"), "Z='9.5'"),
    (("--set", "Dw=0.05"), "Dw=0.05"),
    (("--set", "fi=0.5"), "fi=0.5"),
    (("--set", "fo=0.4"), "fo=0.4"),
    (("--set", "Pd=-1e-6"), "Pd=-1e-06"),
    (("--set", "Rs=0.0148"), "Rs=0.0148"),
    (("--set", "Zz=3"), "'Zz'"),
    (("--set", "Dw=abc"), "Dw='abc'"),
    (("--load", "-5"), "--load"),
], ids=["few-balls", "half-ball", "ball-too-big", "inner-groove", "outer-groove",
        "negative-clearance", "journal-misfit", "unknown-key", "not-a-number", "load"])
def test_bad_geometry_is_one_line_exit_2_and_writes_nothing(tmp_path, args, words):
    out = tmp_path / "b.json"
    proc = run("bearing", "show", "6205", *args, "--json", str(out))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


def test_an_unknown_bearing_names_the_nearest():
    with pytest.raises(ParameterError, match="did you mean '6205'"):
        bearing_show("6206")


def test_a_named_bearing_fills_the_lumped_ring_and_a_key_beside_it_wins():
    """``bearing = "6205"`` gives Rb, Rm, Mb, Jb, the ratings and the width that the geometry
    gives (``bearing show``'s), each unless given beside it; a drop with it is the drop with
    those values set by hand, bit for bit."""
    import rotordrop as rd
    shown = bearing_show("6205")
    p = rd.Params().replace(bearing="6205", Rs=0.0123)
    ring = shown["inner_ring"]
    assert (p.Rb, p.Rm, p.Mb, p.Jb) == (ring["Rb"], ring["Rm"], ring["Mb"], ring["Jb"])
    assert (p.bearing_C, p.bearing_C0) == (shown["C_N"], shown["C0_N"])
    assert p.bearing_width == shown["geometry"]["B"]
    assert rd.Params().replace(bearing="6205", Rs=0.0123, Mb=0.2).Mb == 0.2
    by_hand = rd.Params().replace(Rs=0.0123, Rb=p.Rb, Rm=p.Rm, Mb=p.Mb, Jb=p.Jb,
                                  bearing_C=p.bearing_C, bearing_C0=p.bearing_C0,
                                  bearing_width=p.bearing_width)
    runs = [rd.simulate(q, control="velocity", force=40.0, duration=0.02, record_every=100,
                        rrd=False) for q in (p, by_hand)]
    assert runs[0].metrics["max_radial_force_N"] == runs[1].metrics["max_radial_force_N"]
    assert (runs[0].records == runs[1].records).all()


def test_a_bearing_whose_bore_does_not_take_the_journal_is_refused(tmp_path):
    proc = run("simulate", "--set", "bearing=6205", "--duration", "0.01", "--no-rrd",
               "--json", str(tmp_path / "r.json"))
    assert proc.returncode == 2 and not (tmp_path / "r.json").exists()
    line, = proc.stderr.strip().splitlines()
    assert "bearing='6205'" in line and "Rs=0.0148" in line


# the paper's rotor on a ball set: a 6205's geometry scaled to the paper's 30 mm bore (the
# catalogue has no 30 mm ball set); a journal of 14.8 mm then has Table 1's 0.2 mm clearance
SCALED_6205 = {"bearing_model": "balls", **similar("6205", 0.03)}


def test_a_rotor_at_rest_on_its_ball_set_deflects_it_as_bearing_show_says(tmp_path):
    """The paper's rotor, not spinning, no control, dropped onto a ball set (a ball on the load
    line, theta_c0 = 0; the shaft and disk damped so that it settles in 0.5 s): at rest the
    journal carries the rotor's weight and the inner ring sits on the balls displaced from the
    housing by the deflection that ``bearing show`` gives for that load. The drop ran on the
    structure engine."""
    import rotordrop as rd
    for pd in (0.0, 1.2e-5):
        p = rd.Params().replace(**SCALED_6205, Pd=pd, omega0=0.0, Cd=400.0, Cs=400.0)
        r = rd.simulate(p, control="none", duration=0.5, record_every=100, rrd=False)
        assert r.engine == "structure" and r.status == "ok"
        weight = (p.Md + p.Ms) * p.g
        assert float(r["tdb.A.N"][-1]) == pytest.approx(weight, rel=1e-9)
        deflection = float(r["tdb.A.Xb"][-1] - r["tdb.A.Xh"][-1])
        path = tmp_path / f"scaled-{pd}.toml"
        path.write_text("".join(f"{k} = {SCALED_6205[k]!r}\n" for k in ("Dw", "dm", "fi", "fo"))
                        + f"Z = 9\nPd = {pd!r}\n")
        shown = bearing_show(str(path), load=weight)
        assert deflection == pytest.approx(shown["deflection_m"], rel=1e-9)


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_energy_audit_closes_on_a_ball_set(solver):
    """A spinning drop with velocity damping onto the ball set: every joule booked."""
    import rotordrop as rd
    p = rd.Params().replace(**SCALED_6205, Pd=1.2e-5)
    r = rd.simulate(p, control="velocity", force=40.0, duration=0.2, solver=solver,
                    record_every=100, rrd=False)
    audit = r.metrics["energy"]
    assert r.metrics["max_radial_force_N"] > 0.0
    assert abs(audit["relative_residual"]) < 1e-6, audit


def test_a_rotor_files_stations_take_ball_sets():
    """The flywheel's two stations on ball sets, by the rotor's dotted keys: both carry load,
    the audit closes; a bearing whose bore does not take a station's journal is refused with
    the station named."""
    import rotordrop as rd
    params = {f"tdb.{s}.{k}": v for s in "AB" for k, v in {**SCALED_6205, "Pd": 1.2e-5}.items()}
    r = rd.simulate(rotor="flywheel", params=params, control="velocity", force=40.0,
                    duration=0.2, solver="adaptive", rrd=False)
    assert all(st["max_radial_force_N"] > 0.0 for st in r.metrics["stations"].values())
    assert abs(r.metrics["energy"]["relative_residual"]) < 1e-6
    with pytest.raises(ParameterError, match="tdb.A: parameter bearing='6205'"):
        rd.simulate(rotor="flywheel", params={"tdb.A.bearing": "6205"}, duration=0.01,
                    rrd=False)


# --- the bearing chosen for a journal (rotor from-ross) ------------------------------------------
def test_a_journal_that_a_shipped_bore_takes_gets_that_bearing():
    from rotordrop.bearings.catalogue import for_journal
    keys, how = for_journal(0.0124, 2e-4)          # the 6205's 25 mm bore: 0.1 mm clearance
    assert keys == {"bearing": "6205"} and "0.0001 m" in how
    keys, _ = for_journal(0.0084, 2e-4)            # the 6203's 17 mm bore
    assert keys == {"bearing": "6203"}


def test_a_journal_no_shipped_bore_takes_gets_the_6205_made_similar():
    # every length scaled by k: ISO 281's C by k^1.8 (balls under 25.4 mm, f_c a function of
    # Dw / dm alone), ISO 76's C0 by k^2, the ring's mass by k^3 and its inertia by k^5
    from rotordrop.bearings.catalogue import bearing_keys, for_journal
    rs, clearance = 0.025, 2e-4
    keys, how = for_journal(rs, clearance)
    base = bearing_keys(load_bearing("6205")[0])
    k = 2.0 * (rs + clearance) / 0.025
    assert keys["Rb"] == pytest.approx(rs + clearance, rel=1e-12)
    for key, power in (("Dw", 1), ("dm", 1), ("Pd", 1), ("bearing_width", 1), ("Rm", 1),
                       ("bearing_C", 1.8), ("bearing_C0", 2), ("Mb", 3), ("Jb", 5)):
        assert keys[key] == pytest.approx(base[key] * k ** power, rel=1e-9), key
    assert keys["Z"] == 9 and keys["fi"] == 0.52 and "made geometrically similar" in how


def test_the_shipped_ross_example_lands_on_the_bearing_chosen_for_its_journal():
    from rotordrop.bearings.catalogue import for_journal
    from rotordrop.rotors.description import Rotor
    rotor = Rotor.load("ross-example")
    for name, entry in rotor.tdb.items():
        keys, how = for_journal(entry["Rs"], 2e-4)
        assert {k: entry[k] for k in keys} == pytest.approx(keys, rel=1e-12), name
        assert how in rotor.provenance["touch_down_bearings"]
