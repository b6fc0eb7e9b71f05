"""Verification of a flexible rotor converted from ROSS, against ROSS itself (part of
``nox -s verify`` and ``nox -s ross``; they install the extra ``rotordrop[ross]``; without ROSS
these checks fail, saying so).

The rotor is ROSS's ``rotor_example()`` (7 nodes, two disks, two bearings), converted with its
bearings kept as linear stations (the levitated rotor as ROSS sees it) and, for the drops, with
AMBs at its bearing nodes 0 and 6 and touch-down bearings at nodes 1 and 5.

- ``ross_modes``: the damped natural frequencies and log decrements of every lateral mode below
  the cut-off against ``run_modal`` at 0 and at the running speed (0.5 %); ROSS's modes that it
  calls forward or backward are ours too, and gravity sags the rotor towards +X.
- ``ross_campbell``: the Campbell diagram against ``run_campbell`` (0.5 %).
- ``ross_static``: the static deflection under gravity against ``run_static`` (on rigid supports
  at the bearings, as ROSS computes it).
- ``ross_unbalance``: the unbalance response amplitude at four nodes at three speeds against
  ``run_unbalance_response`` (1 %).
- ``flexible_full``: the modal rotor with every mode kept against the unreduced finite-element
  coordinates: a drop's first 30 ms within 1e-6 of the clearance; and the cut-off's (3 kHz)
  effect on a 1 s drop's metrics, stated.
- ``flexible_stiff``: with the shaft's stiffness scaled by 10, 100, 1000 the first 30 ms of the
  drop approach those of the rigid rotor of the same mass, inertias and stations.
"""

from __future__ import annotations

import math

import numpy as np

CUTOFF_HZ = 3000.0
RUNNING_SPEED = 600.0           # rad/s: the shipped ross-example's omega0
FREQUENCY_TOLERANCE = 5e-3      # relative
LOG_DEC_TOLERANCE = 5e-3        # absolute, and relative
STATIC_TOLERANCE = 1e-4         # relative to the largest deflection
UNBALANCE_TOLERANCE = 1e-2      # relative
UNBALANCE_SPEEDS = (100.0, 300.0, 700.0)
UNBALANCE_PROBES = (1, 2, 3, 5)
TDB_NODES = (1, 5)
AMB_NODES = (0, 6)


class Context:
    """ROSS's rotor and its conversions, made once for all the checks."""

    def __init__(self):
        from ..rotors.from_ross import import_ross
        self.ross = import_ross()
        self.model = self.ross.rotor_example()
        self._cache = {}

    def rotor(self, kind: str):
        """``levitated`` (bearings kept linear), ``drop`` (AMBs at 0 and 6), ``drop-full``
        (every mode kept), ``drop-physical`` (unreduced)."""
        from ..rotors import Rotor
        if kind not in self._cache:
            options = {"levitated": dict(amb_nodes=()),
                       "drop": dict(amb_nodes=AMB_NODES),
                       "drop-full": dict(amb_nodes=AMB_NODES, max_frequency=math.inf),
                       "drop-physical": dict(amb_nodes=AMB_NODES, reduce=False)}[kind]
            self._cache[kind] = Rotor.from_ross(self.model, tdb_nodes=TDB_NODES, name=kind,
                                                speed=RUNNING_SPEED, **options)
        return self._cache[kind]

    def structure(self, kind: str):
        from ..params import Params
        from ..rotors.structure import build
        return build(self.rotor(kind), Params())


def ross_lateral_modes(modal, cutoff_hz: float = CUTOFF_HZ) -> list[dict]:
    """ROSS's modes (a ``ModalResults``) that move mostly laterally, below ``cutoff_hz``, as
    dicts of frequency (Hz), log decrement and ROSS's whirl word."""
    evectors = np.asarray(modal.evectors)
    ndof = modal.ndof
    lateral = np.array([i % 6 in (0, 1, 3, 4) for i in range(ndof)])
    whirl = modal.whirl_direction() if callable(modal.whirl_direction) else modal.whirl_direction
    out = []
    for k in range(min(evectors.shape[1], len(modal.wd))):
        v = np.abs(evectors[:ndof, k]) ** 2
        if v[lateral].sum() < 0.5 * v.sum():
            continue
        hz = float(modal.wd[k]) / (2 * math.pi)
        if 0 < hz <= cutoff_hz:
            out.append({"frequency_hz": hz, "log_dec": float(modal.log_dec[k]),
                        "whirl": str(whirl[k]).lower()})
    return sorted(out, key=lambda m: m["frequency_hz"])


def _ours(structure, speed: float) -> list[dict]:
    from ..closed_loop import modes_at
    out = []
    for mode in modes_at(structure, speed):
        lam = mode.eigenvalue
        out.append({"frequency_hz": mode.frequency_hz,
                    "log_dec": -2 * math.pi * lam.real / lam.imag, "whirl": mode.whirl})
    return out


def _pair(ross_modes: list, ours: list) -> list[tuple]:
    """Each ROSS mode with our nearest in frequency."""
    pairs = []
    for m in ross_modes:
        best = min(ours, key=lambda o: abs(o["frequency_hz"] - m["frequency_hz"]))
        pairs.append((m, best))
    return pairs


def check_ross_modes(context: Context, Check):
    s = context.structure("levitated")
    rows, worst_f, worst_ld, whirl_ok, count = [], 0.0, 0.0, True, 0
    for speed in (0.0, RUNNING_SPEED):
        ross_modes = ross_lateral_modes(context.model.run_modal(speed, num_modes=60))
        ours = [o for o in _ours(s, speed) if o["frequency_hz"] <= CUTOFF_HZ * 1.01]
        for m, o in _pair(ross_modes, ours):
            rel = abs(o["frequency_hz"] / m["frequency_hz"] - 1)
            dld = abs(o["log_dec"] - m["log_dec"])
            worst_f = max(worst_f, rel)
            worst_ld = max(worst_ld, dld / max(1.0, abs(m["log_dec"])))
            same = m["whirl"] not in ("forward", "backward") or speed == 0 or \
                m["whirl"] == o["whirl"]
            whirl_ok &= same
            rows.append({"speed_rad_s": speed, "ross_hz": m["frequency_hz"],
                         "ours_hz": o["frequency_hz"], "ross_log_dec": m["log_dec"],
                         "ours_log_dec": o["log_dec"], "ross_whirl": m["whirl"],
                         "ours_whirl": o["whirl"], "relative_difference": rel})
        count += len(ross_modes)
        # every one of our lateral modes below the cut-off has ROSS's counterpart
        extra = [o for o in ours if o["frequency_hz"] <= CUTOFF_HZ and min(
            abs(o["frequency_hz"] / m["frequency_hz"] - 1) for m in ross_modes) > 1e-3]
        whirl_ok &= not extra
    # gravity sags towards +X: the static shape on the bearings
    sag = context.rotor("levitated").matrices.node_rows[:, 0, :] @ s.extras["initial_shape"]
    sags_down = bool(sag[len(sag) // 2] > 0)
    passed = worst_f <= FREQUENCY_TOLERANCE and worst_ld <= LOG_DEC_TOLERANCE and whirl_ok \
        and sags_down and count > 0
    return Check("ross_modes", f"ROSS rotor_example, levitated on its bearings: {count} lateral "
                 f"modes below {CUTOFF_HZ:g} Hz at 0 and {RUNNING_SPEED:g} rad/s against "
                 "run_modal", worst_f, "largest relative frequency difference",
                 f"<= {FREQUENCY_TOLERANCE:g}; log decrement within {LOG_DEC_TOLERANCE:g}; "
                 "ROSS's forward and backward modes the same; gravity sags towards +X",
                 bool(passed), {"modes": rows, "worst_log_dec_difference": worst_ld,
                                "whirl_agrees": bool(whirl_ok),
                                "midspan_sag_m": float(sag[len(sag) // 2])})


def check_ross_campbell(context: Context, Check, speeds=None, frequencies: int = 8):
    speeds = np.linspace(0.0, 2 * RUNNING_SPEED, 7) if speeds is None else np.asarray(speeds)
    s = context.structure("levitated")
    campbell = context.model.run_campbell(speeds, frequencies=frequencies)
    worst, rows = 0.0, []
    for w in speeds:
        modal = campbell.modal_results[w]
        ross_modes = ross_lateral_modes(modal)[:frequencies]
        ours = _ours(s, float(w))
        for m, o in _pair(ross_modes, ours):
            rel = abs(o["frequency_hz"] / m["frequency_hz"] - 1)
            worst = max(worst, rel)
            rows.append({"speed_rad_s": float(w), "ross_hz": m["frequency_hz"],
                         "ours_hz": o["frequency_hz"], "relative_difference": rel})
    return Check("ross_campbell", f"Campbell diagram 0-{2 * RUNNING_SPEED:g} rad/s "
                 f"({len(speeds)} speeds, ROSS's {frequencies} lowest) against run_campbell",
                 worst, "largest relative frequency difference",
                 f"<= {FREQUENCY_TOLERANCE:g}", bool(worst <= FREQUENCY_TOLERANCE and rows),
                 {"rows": rows})


def static_deflection(structure, matrices, g: float) -> np.ndarray:
    """X (m) at every node under gravity ``g`` with the linear stations' points held at zero
    (rigid supports, as ROSS's run_static)."""
    from ..params import Params
    n = structure.n
    rows = np.vstack([st.rows for st in structure.linear])
    system = np.block([[structure.K, rows.T], [rows, np.zeros((rows.shape[0], rows.shape[0]))]])
    force = structure.gravity / Params().g * g
    q = np.linalg.lstsq(system, np.concatenate([force, np.zeros(rows.shape[0])]),
                        rcond=None)[0][:n]
    return matrices.node_rows[:, 0, :] @ q


def check_ross_static(context: Context, Check):
    s = context.structure("levitated")
    static = context.model.run_static()
    ross_y = np.asarray(static.deformation, dtype=float)
    ours_x = static_deflection(s, context.rotor("levitated").matrices, 9.8065)
    worst = float(np.max(np.abs(ours_x + ross_y)) / np.max(np.abs(ross_y)))
    return Check("ross_static", "static deflection under gravity (g = 9.8065 m/s^2, rigid "
                 "supports at the bearings) against run_static: X = -y", worst,
                 "largest difference / largest deflection", f"<= {STATIC_TOLERANCE:g}",
                 bool(worst <= STATIC_TOLERANCE and np.max(ours_x) > 0),
                 {"ross_y_m": ross_y.tolist(), "ours_X_m": ours_x.tolist()})


def unbalance_response(structure, matrices, node: int, me: float, phase: float,
                       speed: float) -> np.ndarray:
    """The complex amplitudes (X, Y) (m) at every node, shape (nn, 2), of the steady response
    to an unbalance ``me`` (kg m) at ``node`` turning at ``speed`` (rad/s), phase from +x of
    ROSS (a force me W^2 (cos, sin)(W t + phase) in ROSS's (x, y), so (-sin, cos) in (X, Y))."""
    from ..rotors.structure import with_linear_stations
    stiffness, damping = with_linear_stations(structure, speed)
    amplitude = me * speed ** 2 * np.exp(1j * phase)
    fx_ross, fy_ross = amplitude, -1j * amplitude       # cos -> 1, sin -> -i
    force = matrices.node_rows[node].T @ np.array([-fy_ross, fx_ross])
    q = np.linalg.solve(stiffness - speed ** 2 * structure.M + 1j * speed * damping, force)
    return np.einsum("kij,j->ki", matrices.node_rows, q)


def check_ross_unbalance(context: Context, Check, node: int = 2, me: float = 1e-3,
                         phase: float = 0.0):
    s = context.structure("levitated")
    mm = context.rotor("levitated").matrices
    forced = context.model.run_unbalance_response(node, me, phase,
                                                  frequency=list(UNBALANCE_SPEEDS))
    response = np.asarray(forced.forced_resp)
    worst, rows = 0.0, []
    for k, w in enumerate(UNBALANCE_SPEEDS):
        ours = unbalance_response(s, mm, node, me, phase, w)
        for probe in UNBALANCE_PROBES:
            x_ross, y_ross = abs(response[6 * probe, k]), abs(response[6 * probe + 1, k])
            ours_y, ours_x = abs(ours[probe, 1]), abs(ours[probe, 0])
            rel = max(abs(ours_y / x_ross - 1), abs(ours_x / y_ross - 1))
            worst = max(worst, rel)
            rows.append({"speed_rad_s": w, "node": probe, "ross_x_m": x_ross,
                         "ours_Y_m": ours_y, "ross_y_m": y_ross, "ours_X_m": ours_x,
                         "relative_difference": rel})
    return Check("ross_unbalance", f"unbalance response ({me:g} kg m at node {node}) at "
                 f"{', '.join(f'{w:g}' for w in UNBALANCE_SPEEDS)} rad/s, nodes "
                 f"{', '.join(map(str, UNBALANCE_PROBES))}, against run_unbalance_response",
                 worst, "largest relative amplitude difference",
                 f"<= {UNBALANCE_TOLERANCE:g}", bool(worst <= UNBALANCE_TOLERANCE), {"rows": rows})


def _journal_difference(a, b) -> float:
    worst = 0.0
    for name in ("A", "B"):
        d = np.hypot(a[f"tdb.{name}.X"] - b[f"tdb.{name}.X"],
                     a[f"tdb.{name}.Y"] - b[f"tdb.{name}.Y"])
        worst = max(worst, float(d.max()))
    return worst


METRIC_KEYS = ("max_radial_force_N", "mean_radial_force_N", "backward_whirl_s",
               "response_form")


# RK4's step on the converted rotor: its touch-down bearings' rings, from the chosen bearings'
# dimensions (0.26 kg), put the friction's stability limit at 0.87 us under its contact forces
RK4_DT = 5e-7


def check_flexible_full(context: Context, runner, Check, duration: float = 1.0,
                        dt: float = RK4_DT):
    """Every mode kept (modal coordinates) against the unreduced finite-element coordinates
    (RK4 at ``dt``); then the 3 kHz cut-off against every mode over a 1 s drop, on the adaptive
    solver: RK4 at 1 us chatters in the friction there (its energy audit warns and misses by
    2.5e-3), the adaptive solver's error control keeps its steps within the friction's
    stability."""
    runs = {}
    for kind in ("drop-full", "drop-physical"):
        runs[kind] = runner.simulate(f"flexible-first-30ms-{kind}", rotor=context.rotor(kind),
                                     control="velocity", force=200.0, duration=0.03, dt=dt,
                                     record_every=1)
    clearance = runs["drop-full"].structure().tdb[0].params.clearance
    worst = _journal_difference(runs["drop-full"], runs["drop-physical"]) / clearance
    long = {}
    for kind in ("drop", "drop-full"):
        r = runner.simulate(f"flexible-1s-{kind}", rotor=context.rotor(kind), control="none",
                            duration=duration, dt=dt, record_every=100, solver="adaptive")
        long[kind] = {name: {k: st.get(k) for k in METRIC_KEYS}
                      for name, st in r.metrics["stations"].items()}
        long[kind]["coordinates"] = context.rotor(kind).matrices.n
        long[kind]["wall_s"] = r.metrics["wall_s"]
        # with no control and Table 1's bearing, the drop's backward whirl can grow until the
        # contact's penetration passes the clearance: a run that ends there says so
        long[kind]["status"] = r.metrics["status_message"] or r.metrics["status"]
    return Check("flexible_full", "ROSS example dropped (velocity 200 N): every mode kept in "
                 "modal coordinates against the unreduced finite-element ones, first 30 ms",
                 worst, "fraction of clearance", "<= 1e-6", bool(worst <= 1e-6),
                 {"truncation_1s_none": long,
                  "modal_coordinates": runs["drop-full"].structure().n,
                  "physical_coordinates": runs["drop-physical"].structure().n})


def rigid_version(rotor):
    """The rigid rotor of a modal rotor's mass, Jp (its spin's), Jt (about the centre of mass)
    and stations (at their nodes' z from the centre of mass), with no lateral damping."""
    from ..rotors import Rotor
    mm = rotor.matrices
    t, r = mm.translation[0], mm.rotation[0]
    mass = float(t @ mm.M @ t)
    jt = float(r @ mm.M @ r)
    z_cm = mm.z_cm

    def z(entry):
        return float(mm.node_z[entry["node"]] - z_cm)

    data = rotor.to_dict()
    head = {k: v for k, v in data["rotor"].items() if k in ("Cd_psi", "Td", "w_eps", "omega0",
                                                            "psi0", "unbalance_scale")}
    out = {"rotor": {"kind": "rigid", "description": f"rigid version of {rotor.name}",
                     "M": mass, "Jp": float(mm.J), "Jt": jt, "Cd": 0.0, **head},
           "unbalance": [{"me": u["me"], "z": z(u), "phase": u["phase"]}
                         for u in data["unbalance"]]}
    for table in ("tdb", "amb", "linear"):
        out[table] = {name: {**{k: v for k, v in entry.items() if k != "node"}, "z": z(entry)}
                      for name, entry in data.get(table, {}).items()}
    return Rotor.from_dict(out, name=f"{rotor.name}-rigid")


def check_flexible_stiff(context: Context, runner, Check, scales=(1.0, 10.0, 100.0, 1000.0),
                         duration: float = 0.03):
    rotor = context.rotor("drop")
    rigid = runner.simulate("flexible-stiff-rigid", rotor=rigid_version(rotor),
                            control="velocity", force=200.0, duration=duration, dt=RK4_DT,
                            record_every=2)
    clearance = rigid.structure().tdb[0].params.clearance
    rows = []
    for scale in scales:
        stiff = rotor.replace({"rotor.stiffness_scale": scale})
        r = runner.simulate(f"flexible-stiff-{scale:g}", rotor=stiff, control="velocity",
                            force=200.0, duration=duration, dt=RK4_DT, record_every=2)
        # each journal from its seat (the flexible rotor's are aligned to its sag)
        worst = 0.0
        for i, st in enumerate(r.structure().tdb):
            seat = rigid.structure().tdb[i].offset
            d = np.hypot(r[f"tdb.{st.name}.X"] - st.offset[0] - rigid[f"tdb.{st.name}.X"]
                         + seat[0],
                         r[f"tdb.{st.name}.Y"] - st.offset[1] - rigid[f"tdb.{st.name}.Y"]
                         + seat[1])
            worst = max(worst, float(d.max()) / clearance)
        peak = max(v["max_radial_force_N"] for v in r.metrics["stations"].values())
        rows.append({"stiffness_scale": scale, "journal_difference_over_clearance": worst,
                     "peak_force_N": peak})
    peak_rigid = max(v["max_radial_force_N"] for v in rigid.metrics["stations"].values())
    differences = [row["journal_difference_over_clearance"] for row in rows]
    falling = all(b < a for a, b in zip(differences, differences[1:]))
    passed = falling and differences[-1] < 0.1 * differences[0]
    return Check("flexible_stiff", f"the flexible ROSS example with its shaft {scales[-1]:g} "
                 f"times stiffer approaches its rigid version (first {duration * 1e3:g} ms, "
                 "velocity 200 N)", differences[-1], "fraction of clearance at the stiffest",
                 "falls with every tenfold stiffness, and by 10x over the range", bool(passed),
                 {"rows": rows, "rigid_peak_force_N": peak_rigid})


def run_ross_checks(runner, Check, add) -> None:
    """Add every ROSS check (each fails, saying why, if ROSS cannot be imported)."""
    from ..errors import ParameterError
    try:
        context = Context()
    except ParameterError as exc:
        for name in ("ross_modes", "ross_campbell", "ross_static", "ross_unbalance",
                     "flexible_full", "flexible_stiff"):
            add(Check(name, "against ROSS", math.nan, "", "ROSS installed", False,
                      {"error": str(exc)}))
        return
    add(check_ross_modes(context, Check))
    add(check_ross_campbell(context, Check))
    add(check_ross_static(context, Check))
    add(check_ross_unbalance(context, Check))
    add(check_flexible_full(context, runner, Check))
    add(check_flexible_stiff(context, runner, Check))
