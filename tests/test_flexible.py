"""Flexible rotors without ROSS: linear stations, the modal reduction on a beam with closed-form
modes, the modal rotor file, and the shipped ``ross-example`` dropped (docs/model.md, "A
flexible rotor"). The comparisons with ROSS itself are in tests/against_ross (``nox -s ross``)."""

import dataclasses
import math
import sys

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.stations.linear import speed_interval
from rotordrop.rotors import Rotor
from rotordrop.rotors.from_ross import LateralModel, modal_arrays, reduce_plane
from rotordrop.rotors.modal import ModalMatrices
from rotordrop.rotors.structure import Layout, LinearStation, build, initial_state, prepare

# --- linear stations ---------------------------------------------------------------------------


@st.composite
def speed_tables(draw):
    """Rising speeds (1 to 6) and a value at each."""
    count = draw(st.integers(1, 6))
    steps = draw(st.lists(st.floats(1.0, 500.0), min_size=count, max_size=count))
    speeds = np.cumsum(steps) - steps[0]
    values = np.array(draw(st.lists(st.floats(-1e7, 1e7), min_size=count, max_size=count)))
    return speeds, values


@given(speed_tables(), st.floats(-100.0, 4000.0))
@example((np.array([0.0, 100.0]), np.array([1.0, 3.0])), 50.0)
@example((np.array([0.0, 100.0]), np.array([1.0, 3.0])), 1e9)
def test_a_coefficient_between_speeds_is_numpy_s_interpolation_held_at_the_ends(table, w):
    speeds, values = table
    qf = np.ascontiguousarray(speeds, dtype=np.float64)
    k, f = speed_interval(qf, 0, len(speeds), w)
    value = values[k] if f == 0.0 else (1 - f) * values[k] + f * values[k + 1]
    assert value == pytest.approx(np.interp(w, speeds, values), rel=1e-12, abs=1e-6)
    station = LinearStation("S", np.zeros((2, 1)), speeds,
                            values[:, None, None] * np.ones((1, 2, 2)), np.zeros((len(speeds),
                                                                                  2, 2)))
    assert station.at(w)[0][0, 0] == pytest.approx(np.interp(w, speeds, values), rel=1e-12,
                                                   abs=1e-6)


LINEAR_ROTOR = """
[rotor]
kind = "rigid"
M = 11.2
Jp = 0.056
Jt = 0.030
[tdb.A]
z = -0.08
[tdb.B]
z = 0.12
[amb.A]
z = -0.06
[linear.seal]
z = 0.05
kxx = 2e5
kxy = 4e4
kyx = -4e4
kyy = 1.5e5
cxx = 300.0
cyy = 250.0
"""


def test_a_constant_linear_station_acts_as_its_matrices_added_to_the_structure():
    """At any state the engine's accelerations with the station equal those of the same rotor
    with B^T K B and B^T C B added to its K and C (cross-coupling included); the station's
    power is booked as the work W_linear, -(K d + C v) . v."""
    rotor = Rotor.from_toml(LINEAR_ROTOR, name="sealed")
    p = rd.Params()
    s = build(rotor, p)
    seal = s.linear[0]
    k, c = seal.at(1000.0)
    merged = dataclasses.replace(
        s, linear=(), K=s.K + seal.rows.T @ k @ seal.rows,
        damping=s.damping + (("seal", seal.rows.T @ c @ seal.rows),))
    rng = np.random.default_rng(3)
    lay, lay2 = Layout.of(s), Layout.of(merged)
    for _ in range(5):
        y = initial_state(s)
        y[:s.n] = rng.normal(0, 5e-5, s.n)
        y[lay.npos:lay.npos + s.n] = rng.normal(0, 1e-2, s.n)
        y2 = initial_state(merged)
        y2[:s.n], y2[lay2.npos:lay2.npos + s.n] = y[:s.n], y[lay.npos:lay.npos + s.n]
        dy = K.structure_rhs_ode(0.0, y, *prepare(s, "none"), K.LAW_OFF)
        dy2 = K.structure_rhs_ode(0.0, y2, *prepare(merged, "none"), K.LAW_OFF)
        acc, acc2 = dy[lay.npos:lay.npos + s.n], dy2[lay2.npos:lay2.npos + s.n]
        assert np.allclose(acc, acc2, rtol=1e-12, atol=1e-12 * np.abs(acc2).max())
        d, v = seal.rows @ y[:s.n], seal.rows @ y[lay.npos:lay.npos + s.n]
        power = -(k @ d + c @ v) @ v
        assert dy[lay.works() + K.SQ_W_LINEAR] == pytest.approx(power, rel=1e-12)


def test_a_linear_station_s_work_closes_the_energy_audit():
    rotor = Rotor.from_toml(LINEAR_ROTOR, name="sealed")
    m = rd.simulate(rotor=rotor, control="velocity", force=40.0, duration=0.05, rrd=False).metrics
    assert m["status"] == "ok"
    work = m["energy"]["external_work_J"]["linear_stations_J"]
    assert work < 0  # the seal's damping takes energy out
    assert abs(m["energy"]["relative_residual"]) < 1e-6


@pytest.mark.parametrize("change, words", [
    (("kxy = 4e4", "kxy = [4e4, 5e4]"), ["kxy", "as long as speeds"]),
    (("kxx = 2e5", "speeds = [100.0, 50.0]\nkxx = 2e5"), ["speeds=", "rising"]),
    (("z = 0.05\n", "zz = 0.05\n"), ["'zz'", "z, speeds"]),
    (("cyy = 250.0", "cyy = \"soft\""), ["cyy='soft'", "number"]),
])
def test_a_bad_linear_station_is_one_line_naming_the_key(change, words):
    text = LINEAR_ROTOR.replace(*change)
    assert text != LINEAR_ROTOR
    with pytest.raises(rd.ParameterError) as error:
        Rotor.from_toml(text, name="bad")
    assert "\n" not in str(error.value)
    for word in words:
        assert word in str(error.value)


# --- the reduction on a beam of closed-form modes ----------------------------------------------
BEAM = {"L": 1.2, "E": 2.1e11, "rho": 7800.0, "d": 0.04}
FREE_FREE = (4.730040745, 7.853204624, 10.995607838, 14.137165491)  # beta L, free-free


def beam(elements: int = 24) -> LateralModel:
    """A free-free Euler-Bernoulli steel beam (no rotary inertia, no gyroscopics) in
    rotordrop's four coordinates a node, assembled from Hermite elements."""
    L, E, rho, d = BEAM["L"], BEAM["E"], BEAM["rho"], BEAM["d"]
    area, inertia = math.pi * d ** 2 / 4, math.pi * d ** 4 / 64
    nodes = elements + 1
    size = 4 * nodes
    M, Kmat = np.zeros((size, size)), np.zeros((size, size))
    le = L / elements
    ke = E * inertia / le ** 3 * np.array([[12, 6 * le, -12, 6 * le],
                                           [6 * le, 4 * le ** 2, -6 * le, 2 * le ** 2],
                                           [-12, -6 * le, 12, -6 * le],
                                           [6 * le, 2 * le ** 2, -6 * le, 4 * le ** 2]])
    me = rho * area * le / 420 * np.array([[156, 22 * le, 54, -13 * le],
                                           [22 * le, 4 * le ** 2, 13 * le, -3 * le ** 2],
                                           [54, 13 * le, 156, -22 * le],
                                           [-13 * le, -3 * le ** 2, -22 * le, 4 * le ** 2]])
    for e in range(elements):
        for plane in (0, 1):
            index = [4 * e + plane, 4 * e + plane + 2, 4 * (e + 1) + plane,
                     4 * (e + 1) + plane + 2]
            M[np.ix_(index, index)] += me
            Kmat[np.ix_(index, index)] += ke
    zeros = np.zeros((size, size))
    return LateralModel(M, Kmat, zeros, zeros, np.zeros((6 * nodes, size)),
                        np.linspace(0.0, L, nodes), np.full(nodes, d / 2), 1e-3, [], [], [])


def beam_hz(k: int) -> float:
    L, E, rho, d = BEAM["L"], BEAM["E"], BEAM["rho"], BEAM["d"]
    area, inertia = math.pi * d ** 2 / 4, math.pi * d ** 4 / 64
    return FREE_FREE[k] ** 2 / (2 * math.pi * L ** 2) * math.sqrt(E * inertia / (rho * area))


def test_the_reduction_keeps_a_free_free_beam_s_closed_form_modes():
    """Rigid-body modes of mass m and Jt = m L^2 / 12 about the middle; the first four flexible
    modes at (beta L)^2 / (2 pi L^2) sqrt(EI / rho A) within 1e-4 on 24 elements."""
    model = beam()
    plane = reduce_plane(model, 2 * beam_hz(3), station_nodes=())
    mass = BEAM["rho"] * math.pi * BEAM["d"] ** 2 / 4 * BEAM["L"]
    assert plane.mass == pytest.approx(mass, rel=1e-12)
    assert plane.Jt == pytest.approx(mass * BEAM["L"] ** 2 / 12, rel=1e-12)
    assert plane.z_cm == pytest.approx(BEAM["L"] / 2, rel=1e-12)
    flexible = plane.frequency_hz[2:]
    assert len(flexible) == plane.kept >= 4
    for k in range(4):
        assert flexible[k] == pytest.approx(beam_hz(k), rel=1e-4)
    # mass-normalised, K diagonal
    px = [4 * k + j for k in range(25) for j in (0, 2)]
    mp = plane.basis.T @ model.M[np.ix_(px, px)] @ plane.basis
    kp = plane.basis.T @ model.K[np.ix_(px, px)] @ plane.basis
    assert np.allclose(mp, np.eye(mp.shape[0]), atol=1e-10)
    assert np.allclose(kp, np.diag(np.diag(kp)), atol=1e-8 * np.abs(kp).max())


def test_the_static_correction_restores_the_static_response_at_a_station():
    """With two flexible modes kept, a force at a station node deflects it as the full model
    does once the residual flexibility there is in the basis (and not without it)."""
    model = beam()
    node = 3
    px = [4 * k + j for k in range(25) for j in (0, 2)]
    Kp = model.K[np.ix_(px, px)]
    force = np.zeros(len(px))
    force[2 * node] = 1.0

    def flexible_response(plane):
        """The static response to the force of the basis's flexible columns (the rigid-body
        modes take its inertia share)."""
        basis = plane.basis[:, 2:]
        return basis @ ((basis.T @ force) / (basis.T @ Kp @ basis).diagonal())

    full = flexible_response(reduce_plane(model, math.inf, station_nodes=()))
    truncated = reduce_plane(model, 1.5 * beam_hz(1), station_nodes=())
    corrected = reduce_plane(model, 1.5 * beam_hz(1), station_nodes=(node,))
    assert (truncated.corrections, corrected.corrections) == (0, 1)
    assert abs(flexible_response(truncated)[2 * node] / full[2 * node] - 1) > 1e-3
    assert flexible_response(corrected)[2 * node] == pytest.approx(full[2 * node], rel=1e-9)


def test_modal_arrays_of_the_beam_read_back_and_scale():
    """The arrays validate and save; stiffness_scale s multiplies every flexible frequency by
    sqrt(s) and leaves the rigid-body ones at zero; modal_damping puts zeta on each."""
    model = beam(12)
    arrays = modal_arrays(model, reduce_plane(model, 3000.0, station_nodes=(2, 10)))
    mm = ModalMatrices.from_arrays(arrays)
    M, Kmat, _, modal = mm.shaped(4.0, 0.02)
    w2 = np.sort(np.linalg.eigvalsh(np.linalg.solve(M, Kmat)))
    base = np.sort(np.linalg.eigvalsh(np.linalg.solve(M, mm.K)))
    assert np.allclose(w2[:4], 0.0, atol=1e-6 * w2.max())
    assert np.allclose(np.sqrt(w2[4:]), 2 * np.sqrt(base[4:]), rtol=1e-9)
    # zeta = c / (2 w) on each mass-normalised flexible coordinate (M = I, K diagonal)
    flexible = mm.flexible > 0.5
    zeta = np.diag(modal)[flexible] / (2 * np.sqrt(np.diag(Kmat)[flexible]))
    assert np.allclose(zeta, 0.02, rtol=1e-6)


# --- the shipped flexible rotor ----------------------------------------------------------------
def test_the_shipped_ross_example_reads_without_ross_and_hangs_sagged_on_its_ambs(monkeypatch):
    monkeypatch.setitem(sys.modules, "ross", None)     # import ross fails
    rotor = Rotor.load("ross-example")
    s = build(rotor, rd.Params())
    mm = rotor.matrices
    assert rotor.kind == "modal" and mm.nodes == 7 and s.n == mm.n
    shape = s.extras["initial_shape"]
    sag = mm.node_rows[:, 0, :] @ shape
    # the AMB points (nodes 0 and 6) at the centre, the shaft sagging towards +X between
    for st in s.amb:
        assert np.allclose(st.rows @ shape, 0.0, atol=1e-12)
    assert sag[3] > sag[1] > 0 and sag[3] > 1e-4
    assert np.allclose(sag, sag[::-1], rtol=1e-9)   # symmetric rotor
    # the touch-down bearings aligned with the journals there
    for st in s.tdb:
        assert st.offset[0] == pytest.approx(float(st.rows[0] @ shape), rel=1e-12)
    # the weight it hangs by: each AMB half of M g
    weight = float(s.translation[0] @ s.gravity)
    assert weight == pytest.approx(rotor.provenance["mass_kg"] * rd.Params().g, rel=1e-9)
    assert np.allclose(s.weight_shares(), weight / 2, rtol=1e-9)


@pytest.mark.parametrize("control", ["none", "velocity", "whirl"])
def test_the_flexible_rotor_drops_and_its_energy_audit_closes(control):
    # RK4 at 0.5 us: the chosen bearings' rings (0.26 kg) put the friction's stability limit
    # at 0.87 us under the 88 kg rotor's contact forces
    r = rd.simulate(rotor="ross-example", control=control, force=315.0, duration=0.05,
                    dt=5e-7, rrd=False)
    m = r.metrics
    assert m["status"] == "ok"
    assert abs(m["energy"]["relative_residual"]) < 1e-6
    assert set(m["stations"]) == {"A", "B"}
    assert all(v["first_contact_s"] > 0 for v in m["stations"].values())


def test_a_modal_rotor_file_s_problems_are_one_line(tmp_path):
    rotor = Rotor.load("ross-example")
    path = rotor.save(tmp_path / "mine.toml")
    assert Rotor.load(path).matrices.sha256 == rotor.matrices.sha256
    text = path.read_text()
    cases = [(text.replace("node = 1  ", "node = 9  "), ["node=9", "0..6"]),
             (text.replace('matrices = "mine.npz"', 'matrices = "gone.npz"'), ["gone.npz",
                                                                              "no such file"]),
             (text.replace(rotor.matrices.sha256, "0" * 64), ["SHA-256", "convert"])]
    for body, words in cases:
        bad = tmp_path / "bad.toml"
        bad.write_text(body)
        (tmp_path / "bad.npz").write_bytes((tmp_path / "mine.npz").read_bytes())
        with pytest.raises(rd.ParameterError) as error:
            Rotor.load(bad)
        assert "\n" not in str(error.value)
        for word in words:
            assert word in str(error.value), str(error.value)


def test_converting_without_ross_says_how_to_install_it(monkeypatch, capsys, tmp_path):
    from rotordrop.cli import main
    monkeypatch.setitem(sys.modules, "ross", None)
    code = main(["rotor", "from-ross", "ross:rotor_example", "--tdb", "1,5", "--amb", "0,6",
                 "--out", str(tmp_path / "r.toml")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "pip install 'rotordrop[ross]'" in err
    assert not (tmp_path / "r.toml").exists()


def test_a_recording_of_the_flexible_rotor_has_its_deflected_shaft_and_its_modes(tmp_path):
    from rerun.chunk import RrdReader
    path = tmp_path / "flex.rrd"
    r = rd.simulate(rotor="ross-example", control="velocity", force=315.0, duration=0.02,
                    dt=5e-7, rrd=path)
    assert r.status == "ok"
    chunks = list(RrdReader(str(path)).stream())
    entities = {c.entity_path for c in chunks}
    for entity in ("/orbit/A/journal", "/orbit/B/journal", "/axis/line", "/modes/energy",
                   "/modes/amplitude", "/force/amb/B"):
        assert entity in entities
    s = r.structure()
    shaft = next(c for c in chunks if c.entity_path == "/axis/line" and not c.is_static)
    strips = shaft.to_record_batch().column("LineStrips3D:strips").to_pylist()
    # one strip a row through every node, z along the spin from the centre of mass
    first = strips[0][0]
    assert len(first) == 7
    assert [p[2] for p in first] == pytest.approx(list(s.extras["node_z"]), abs=1e-6)
    names = next(c for c in chunks if c.entity_path == "/modes/energy" and c.is_static)
    labels = names.to_record_batch().column("SeriesLines:names").to_pylist()[0]
    assert len(labels) == s.n // 2 and labels[0].startswith("rigid") and "80.61 Hz" in labels[2]


def test_the_levitated_bending_stress_at_the_disks_is_the_simply_supported_beam_s():
    """Hung at its AMBs (the shaft's ends) under gravity, the moment at a disk of ROSS's
    example is the simply supported beam's: R z - w z^2 / 2 with R half the weight and w the
    shaft's weight a metre; sigma = M r / I with the shaft's 50 mm section (within 1 %:
    Timoshenko elements, the disks' rotary inertia)."""
    from rotordrop.rotors.modal import bending_stress
    rotor = Rotor.load("ross-example")
    s = build(rotor, rd.Params())
    g = rd.Params().g
    mass = rotor.provenance["mass_kg"]
    shaft_mass = mass - 2 * 32.58972765304033        # the two disks of ROSS's example
    w = shaft_mass * g / 1.5
    z = 0.5                                           # the disk at node 2
    moment = mass * g / 2 * z - w * z ** 2 / 2
    sigma = moment * 0.025 / (math.pi * 0.05 ** 4 / 64)
    stress = bending_stress(s, s.extras["initial_shape"][None, :])[0]
    assert list(s.extras["stress_nodes"]) == [2, 4]
    assert stress == pytest.approx([sigma, sigma], rel=1e-2)


def test_the_matrices_digest_is_of_the_arrays_not_of_an_archive(tmp_path):
    """The SHA-256 that a rotor file records is of the arrays' names, dtypes, shapes and bytes,
    so it is the same on every Python release (a zip archive written in memory was not: Python
    3.11.2 and 3.11.7 wrote different bytes, and a fresh clone on 3.11.2 refused the shipped
    ross-example); a file recording the older archive digest still loads."""
    from rotordrop.rotors.modal import ModalMatrices, content_digest
    rotor = Rotor.load("ross-example")
    arrays = dict(rotor.matrices.arrays)
    # the same values in another memory order and byte order: the same digest
    again = {k: (np.asfortranarray(v).astype(v.dtype.newbyteorder(">")) if v.ndim else v)
             for k, v in arrays.items()}
    assert content_digest(again) == rotor.matrices.sha256
    changed = dict(arrays)
    changed["M"] = arrays["M"] * (1 + 1e-15)
    assert content_digest(changed) != rotor.matrices.sha256
    path = rotor.save(tmp_path / "mine.toml")
    legacy = ModalMatrices.load(tmp_path / "mine.npz").archive_digest()
    assert legacy != rotor.matrices.sha256
    path.write_text(path.read_text().replace(rotor.matrices.sha256, legacy))
    assert Rotor.load(path).matrices.sha256 == rotor.matrices.sha256
