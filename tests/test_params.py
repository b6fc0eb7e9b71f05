"""Parameters: Table 1 defaults, validation messages, TOML round trip, overrides."""

import math

import pytest

import rotordrop as rd
from rotordrop.params import ParameterError, describe, load_toml, parse_assignment
from rotordrop.drivers import structure_stability_limit
from rotordrop.run_plan import plan

TABLE_1 = dict(Md=4, Ms=1.6, Mb=0.4, Mh=1, Jd=0.0023, Js=0.0012, Jb=0.0001, Ks=2e6, Kb=3e6,
               Kc=5e8, Khx=1e9, Khy=1e9, Ks_psi=17700, Cs_psi=0.0002, Cd_psi=0.0002,
               Cb_psi=0.002, Cs=150, Cb=90, Cc=2000, Cd=1, Chx=2, Chy=2, ed=3e-5, Rs=0.0148,
               Rb=0.015, Rm=0.02175, g=9.81, Td=0.2, N0=2, mu_d=0.3, mu_s=0.5, mu_psi=0.03,
               psi0=0, omega0=1000)


def test_defaults_are_table_1():
    p = rd.Params()
    for key, value in TABLE_1.items():
        assert getattr(p, key) == value, key
    assert p.clearance == pytest.approx(0.2e-3)


def test_every_key_has_unit_and_meaning():
    for row in describe():
        assert row["meaning"], row["key"]
        if row["kind"] not in ("choice", "bool", "text"):  # a name has no unit
            assert row["unit"], row["key"]


def test_toml_round_trip(tmp_path):
    p = rd.Params(Kc=1.234567890123e9, friction_law="stribeck", ring_gravity=True, psi0=-0.1)
    path = tmp_path / "p.toml"
    p.save_toml(path)
    assert load_toml(path) == p


@pytest.mark.parametrize("changes, words", [
    ({"Md": -1.0}, ["Md=-1.0", "> 0"]),
    ({"Kc": 0.0}, ["Kc=0.0", "> 0"]),
    ({"Cs": -1.0}, ["Cs=-1.0", ">= 0"]),
    ({"Jd": math.nan}, ["Jd=nan", "finite"]),
    ({"Ks": math.inf}, ["Ks=inf", "finite"]),
    ({"Rs": 0.015}, ["Rs=0.015", "smaller than", "Rb"]),
    ({"mu_s": 0.1}, ["mu_s=0.1", "mu_d"]),
    ({"friction_law": "viscous"}, ["friction_law", "coulomb", "stribeck"]),
    ({"x0": 3e-4}, ["x0", "clearance"]),
])
def test_bad_values_name_parameter_value_and_rule(changes, words):
    with pytest.raises(ParameterError) as info:
        rd.Params().replace(**changes)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_unknown_key_suggests_the_nearest():
    with pytest.raises(ParameterError, match="did you mean 'Khx'"):
        parse_assignment("Kx=1e9")
    with pytest.raises(ParameterError, match="did you mean 'mu_s'"):
        rd.Params().replace(mu_S=0.4)


def test_set_parses_types():
    assert parse_assignment("Kc=1e9") == ("Kc", 1e9)
    assert parse_assignment("ring_gravity=true") == ("ring_gravity", True)
    assert parse_assignment("contact_law=hunt_crossley") == ("contact_law", "hunt_crossley")
    with pytest.raises(ParameterError, match="KEY=VALUE"):
        parse_assignment("Kc")
    with pytest.raises(ParameterError, match="give a number"):
        parse_assignment("Kc=stiff")


def test_malformed_toml_names_the_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("Kc = 1e9\nMd = = 4\n")
    with pytest.raises(ParameterError, match="line 2"):
        load_toml(path)


@pytest.mark.parametrize("kwargs, words", [
    ({"duration": 0.0}, ["duration=0.0", "> 0"]),
    ({"duration": -1.0}, ["duration=-1.0"]),
    ({"dt": 0.0}, ["dt=0.0"]),
    ({"dt": math.nan}, ["dt=nan"]),
    ({"force": -5.0}, ["force=-5.0"]),
    ({"control": "pid"}, ["control='pid'", "velocity"]),
    ({"record_every": 0}, ["record_every=0"]),
    ({"duration": 1e-5, "dt": 3e-6}, ["whole number of steps"]),
])
def test_bad_run_inputs(kwargs, words):
    with pytest.raises(ParameterError) as info:
        plan(**kwargs)
    for word in words:
        assert word in str(info.value)


def _paper_limit(p, force=40.0):
    from rotordrop.rotors.structure import paper_structure
    return structure_stability_limit(paper_structure(p), force, ("velocity",))


def test_step_beyond_stability_limit_is_refused_with_the_limit():
    limit, element = _paper_limit(rd.Params())
    assert 1e-6 < limit < 1e-4
    with pytest.raises(ParameterError) as info:
        plan(dt=2 * limit, duration=1000 * 2 * limit)
    assert f"{limit:.3g}" in str(info.value)
    assert element in str(info.value)


def test_stability_limit_is_real():
    """Below the limit RK4 runs; far above it, it blows up (checked by bypassing the check)."""
    import dataclasses
    from rotordrop import kernels as K
    from rotordrop.drivers import StructureDriver
    p = rd.Params()
    limit, _ = _paper_limit(p)

    def run(dt, steps):
        base = plan(p, "velocity", 40.0, duration=1e-3, dt=1e-6, record_every=1000)
        # the plan at a step it would refuse, with the records and windows for it
        run = dataclasses.replace(base, dt=dt, steps=steps, duration=steps * dt,
                                  records=steps // 1000 + 1, steps_per_window=1000)
        driver = StructureDriver(run, 40.0, 10_000)
        y = driver.y0.copy()
        status, _ = driver.rk4(y, 0, steps)
        return status

    assert run(0.5 * limit, int(0.05 / (0.5 * limit))) == K.STATUS_OK
    assert run(20 * limit, int(0.05 / (20 * limit))) != K.STATUS_OK


def test_recording_too_large_for_memory():
    with pytest.raises(ParameterError, match="GiB"):
        plan(duration=1e5, dt=1e-6, record_every=1)


def test_params_validate_on_construction():
    with pytest.raises(ParameterError, match="Md=-1"):
        rd.Params(Md=-1)


def test_simulate_takes_a_dict_of_overrides():
    result = rd.simulate({"Chx": 20.0}, control="none", duration=1e-3, rrd=False)
    assert result.params.Chx == 20.0 and result.params.Md == 4.0
    with pytest.raises(ParameterError, match="Kx"):
        rd.simulate({"Kx": 1.0}, duration=1e-3, rrd=False)
