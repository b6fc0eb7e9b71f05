"""The kernels' array layouts declared once, as data (kernels/layout.py, ``LAYOUTS``): the
kernels' constants, the header, the state's names and units, the recording's energy flows and
the energy audit's keys all come from the declaration; these tests hold it against what the
kernels read and write and what a run reports."""

import re
from pathlib import Path

import numpy as np
import pytest

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.kernels.structure import header

PACKAGE = Path(rd.__file__).resolve().parent
DECLARED = {"SQ_": K.RUN_WORKS, "ST_": K.STATION_QUADRATURES, "FQ_": K.FACE_QUADRATURES,
            "AQ_": K.AXIAL_QUADRATURES}
EVERY = {prefix: layout.slots for prefix, layout in K.LAYOUTS.items()}


def test_each_layout_is_its_declaration():
    for prefix, slots in EVERY.items():
        assert [getattr(K, prefix + s.const) for s in slots] == list(range(len(slots)))
        assert len({s.name for s in slots}) == len(slots)
        assert all(s.unit and s.meaning and s.owner for s in slots), prefix
    for slots in DECLARED.values():
        assert all(s.role in ("dissipation", "work", "integral") for s in slots)
        assert all(s.label for s in slots if s.role != "integral")   # every flow is recorded
    assert set(DECLARED) < set(EVERY)
    assert [getattr(K, layout.count) for layout in K.LAYOUTS.values()] == [
        len(s) for s in EVERY.values()]
    assert all(layout.what for layout in K.LAYOUTS.values())


def test_the_header_reads_every_declared_slot():
    """``header(qi)`` gives the engine the SI_HEAD declared entries in their order, masked
    non-negative, and no more."""
    qi = np.arange(K.SI_HEAD + 3, dtype=np.int64)
    assert header.py_func(qi) == tuple(range(K.SI_HEAD))
    assert header.py_func(np.full(K.SI_HEAD, -2, dtype=np.int64)) == (
        (-2 & K.INDEX_MASK,) * K.SI_HEAD)


def test_every_constant_the_package_reads_is_declared():
    used, prefixes = set(), "|".join(prefix[:-1] for prefix in EVERY)
    for path in set(PACKAGE.rglob("*.py")) - {PACKAGE / "kernels" / "layout.py"}:
        used |= set(re.findall(rf"\b((?:{prefixes})_[A-Z](?:[A-Z0-9_]*[A-Z0-9])?)\b",
                               path.read_text()))
    declared = {prefix + s.const for prefix, slots in EVERY.items() for s in slots} | {
        layout.count for layout in K.LAYOUTS.values()}
    assert used - declared == set()


def test_the_records_auxiliary_names_are_the_declarations():
    from rotordrop.drivers import AMB_AUX, AUX_NAMES, AUX_UNITS
    r = rd.simulate(duration=0.001, rrd=False)
    assert [r.names.index(f"tdb.A.{s.name}") for s in K.AUXILIARY] == list(
        range(r.names.index("tdb.A.N"), r.names.index("tdb.A.N") + K.NAUX))
    assert AUX_NAMES == tuple(s.name for s in K.AUXILIARY)
    assert all(r.units[f"tdb.A.{n}"] == u for n, u in zip(AUX_NAMES, AUX_UNITS))
    assert set(AMB_AUX) == {s.name for s in K.AUXILIARY if s.owner == "amb"}


def test_the_engine_writes_every_declared_quadrature():
    """Each slot is the target of the right-hand side (``dy[... + PREFIX_CONST]``): the
    engine's or a station kind's leaf."""
    source = "".join(path.read_text() for path in [PACKAGE / "kernels" / "structure.py",
                                                   *sorted((PACKAGE / "stations").glob("*.py"))])
    for prefix, slots in DECLARED.items():
        for s in slots:
            assert re.search(rf"dy\[[^\]]*\b{prefix}{s.const}\]", source), prefix + s.const


@pytest.fixture(scope="module")
def vertical_drop():
    return rd.simulate(rotor="vertical-flywheel", duration=0.05, record_every=10, rrd=False)


def test_the_names_point_at_what_the_run_reports(vertical_drop):
    """The recorded columns under the declared names end where the run's metrics and audit
    do: the impulses give the mean forces, the energies the audit's entries."""
    r, m = vertical_drop, vertical_drop.metrics
    t = r.time[-1]
    assert t == pytest.approx(0.05)
    for station, st in m["stations"].items():
        assert r[f"tdb.{station}.impulse_N"][-1] / t == pytest.approx(
            st["mean_radial_force_N"], rel=1e-9, abs=1e-9)
    face = m["stations"]["A"]
    assert r["tdb.A.axial_impulse_N"][-1] / t == pytest.approx(face["mean_axial_force_N"],
                                                              rel=1e-9)
    audit = m["energy"]
    for prefix, slots in DECLARED.items():
        for s in slots:
            if s.role == "integral" or (s.owner == "linear station"):
                continue
            owners = ([""] if prefix in ("SQ_", "AQ_") else
                      [f"tdb.{n}." for n in (["A"] if prefix == "FQ_" else "AB")])
            book = audit["external_work_J"] if s.role == "work" else audit["dissipated_J"]
            for owner in owners:
                assert r[owner + s.name][-1] == pytest.approx(book[owner + s.audit_key],
                                                              rel=1e-12, abs=1e-15)
