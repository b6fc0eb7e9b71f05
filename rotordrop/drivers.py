"""The kernels' drivers for :func:`rotordrop.simulate`: each owns the arrays its kernels read and
write, advances them chunk by chunk, and turns their accumulators into metrics.

:class:`StructureDriver` runs any rotor, the paper's included, as a linear structure joined to
stations (:mod:`rotordrop.kernels.structure`), for one loop per integrator
(:mod:`rotordrop.simulation`), and gives the metrics per touch-down bearing.
"""

from __future__ import annotations

import math
import mmap

import numpy as np

from . import forms as F
from . import kernels as K
from .params import Params
from .rotors import structure as S
from .stations import bushing

RK4_STABILITY_RADIUS = K.RK4_STABILITY_RADIUS
# the paper's 11-DOF state by name: the columns of a result saved before the one engine, and
# the bare names (Xb, N, ...) that the paper's rotor on the engine also answers to
STATE_NAMES = ("Xd", "Yd", "psi_d", "Xs", "Ys", "psi_s", "Xb", "Yb", "psi_b", "Xh", "Yh",
               "Xd_dot", "Yd_dot", "psi_d_dot", "Xs_dot", "Ys_dot", "psi_s_dot", "Xb_dot",
               "Yb_dot", "psi_b_dot", "Xh_dot", "Yh_dot", "i_x", "i_y",
               "E_shaft_damping", "E_disk_damping", "E_shaft_torsion_damping",
               "E_disk_torsion_damping", "E_ring_damping", "E_ring_rotation_damping",
               "E_housing_damping", "E_contact_damping", "E_sliding_friction",
               "E_rolling_friction", "W_unbalance", "W_load_torque", "W_amb", "impulse_N",
               "miner_rad")
STATE_UNITS = (("m", "m", "rad") * 3 + ("m", "m") + ("m/s", "m/s", "rad/s") * 3
               + ("m/s", "m/s") + ("A", "A") + ("J",) * 13 + ("N s", "rad"))
# each station's auxiliary values, as kernels.layout declares them (AUXILIARY)
AUX_NAMES = tuple(slot.name for slot in K.AUXILIARY)
AUX_UNITS = tuple(slot.unit for slot in K.AUXILIARY)
TDB_AUX = tuple(slot.name for slot in K.AUXILIARY if slot.owner == "contact")
AMB_AUX = tuple(slot.name for slot in K.AUXILIARY if slot.owner == "amb")
ARRAY_NAMES = ("time",) + STATE_NAMES + AUX_NAMES
ARRAY_UNITS = dict(zip(ARRAY_NAMES, ("s",) + STATE_UNITS + AUX_UNITS))
STRUCTURE_ENERGY_NAMES = tuple(slot.name for slot in K.ENERGY_TERMS)
POPULATE_MIN_BYTES = 4 << 20
# the response forms by severity: the worst station is the one whose form ranks highest
SEVERITY = {"free_flight": 0, "oscillation": 1, "jump": 2, "forward_whirl": 3,
            "backward_whirl": 4}


def record_array(rows: int, width: int) -> np.ndarray:
    """A zeroed float64 array of shape (rows, width) for a kernel to record into.

    Large ones are mapped with their pages populated at once, in 4 KiB pages (Linux's
    MAP_POPULATE, no transparent huge pages): numpy's zeros ask for huge pages, and a
    fragmented machine then compacts memory inside the kernel's first writes, which cost
    0.03-0.4 s for a 5 s run's 188 MB, varying from run to run; populating costs 0.045 s.
    Elsewhere, and for small arrays, ``np.zeros``.
    """
    nbytes = rows * width * 8
    populate = getattr(mmap, "MAP_POPULATE", None)
    if populate is None or nbytes < POPULATE_MIN_BYTES:
        return np.zeros((rows, width))
    buffer = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS | populate)
    return np.frombuffer(buffer, dtype=np.float64).reshape(rows, width)


# --- stability of RK4 ---------------------------------------------------------------------------
def _contact_stiffness(p: Params, load: float) -> tuple[float, float]:
    """The contact's stiffness (N/m) and damping (N s/m) at ``load`` (N)."""
    if p.contact_law == "hunt_crossley":
        deflection = (max(load, p.N0) / p.Kc_hc) ** (2.0 / 3.0)
        return 1.5 * p.Kc_hc * math.sqrt(deflection), 1.5 * p.alpha_hc * max(load, p.N0)
    return p.Kc, p.Cc


def tdb_rates(p: Params, point_mobility: float, mobility: float, load: float,
              where: str = "") -> dict:
    """The fastest rates (rad/s or 1/s) of one touch-down bearing: its contact on a journal of
    mobility ``point_mobility`` (1/kg), its ring and housing, and the friction law's slope at
    ``load`` (N) on the slip's ``mobility`` (1/kg); keyed by the element's description."""
    pair = point_mobility + 1.0 / p.Mb
    k_contact, c_contact = _contact_stiffness(p, load)
    if p.bearing_model == "balls":
        kb, kb_name = _ball_set_stiffness(p), "the ball set's stiffness at C0"
    else:
        kb, kb_name = p.Kb, "Kb"
    return _ring_rates(p, mobility, load, where, k_contact, c_contact, pair, kb, kb_name)


def _ball_set_stiffness(p: Params) -> float:
    """The ball set's radial stiffness (N/m) at its static rating C0: the stiffest it gets
    under a load a bearing is meant to carry (the ring's rates with balls use it for Kb)."""
    from .params import ball_set
    balls = ball_set(p)
    return balls.under_load(balls.static_rating())["stiffness_N_per_m"]


# the element of the radial friction law's slope among a station's rates
RADIAL_FRICTION = "friction regularisation (mu_s*N/v_eps"


def _ring_rates(p, mobility, load, where, k_contact, c_contact, pair, kb, kb_name) -> dict:
    """:func:`tdb_rates` with the ring's radial stiffness ``kb`` (N/m), named ``kb_name``."""
    return {
        f"{where}contact stiffness (Kc={k_contact:g} N/m between journal and ring)":
            math.sqrt(k_contact * pair),
        f"{where}contact damping (Cc={c_contact:g} N s/m)": c_contact * pair,
        f"{where}housing support stiffness (Khx={p.Khx:g}, Khy={p.Khy:g} N/m)":
            math.sqrt((kb + max(p.Khx, p.Khy)) / p.Mh),
        f"{where}ring stiffness ({kb_name}={kb:g} N/m)": math.sqrt(kb * (1.0 / p.Mb + 1.0 / p.Mh)),
        f"{where}ring damping (Cb={p.Cb:g} N s/m)": p.Cb * (1.0 / p.Mb + 1.0 / p.Mh),
        f"{where}housing damping (Chx={p.Chx:g}, Chy={p.Chy:g} N s/m)":
            (max(p.Chx, p.Chy) + p.Cb) / p.Mh,
        f"{where}ring rotational damping (Cb_psi={p.Cb_psi:g} N m s/rad)":
            p.Cb_psi * bushing.ring_inverse_inertia(p),
        f"{where}{RADIAL_FRICTION} at N={load:.4g} N, v_eps={p.v_eps:g} "
        "m/s)": p.mu_s * load / p.v_eps * mobility,
        f"{where}rolling-torque regularisation (w_eps={p.w_eps:g} rad/s)":
            p.mu_psi * (p.N0 + load) * p.Rm / p.w_eps * bushing.ring_inverse_inertia(p),
    }


def face_rates(s: S.Structure) -> dict:
    """The fastest rates of each face station of a rotor with faces: the face contact's
    stiffness and damping between the rotor and the inner ring, the ring's axial support, and
    the face's friction (D3: mu_s N_a / v_eps on the slip's mobility R_face^2 (1/Jb + 1/J), at
    the load of the rotor's weight along z and the axial load)."""
    ax = s.axial
    load = ax["mass"] * ax["g_z"] + abs(ax["axial_load"])
    spin = float(np.linalg.inv(s.J)[s.main_spin, s.main_spin])
    rates = {}
    for f in ax["faces"]:
        st = s.tdb[f["station"]]
        p = st.params
        pair = 1.0 / ax["mass"] + 1.0 / f["mb"]
        where = f"tdb.{st.name} face "
        rates[f"{where}contact stiffness (Kc_axial={f['kc']:g} N/m)"] = math.sqrt(f["kc"] * pair)
        rates[f"{where}contact damping (Cc_axial={f['cc']:g} N s/m)"] = f["cc"] * pair
        rates[f"{where}ring support (Kb_axial={f['kb']:g} N/m)"] = math.sqrt(f["kb"] / f["mb"])
        rates[f"{where}ring support damping (Cb_axial={f['cb']:g} N s/m)"] = f["cb"] / f["mb"]
        rates[f"{where}friction regularisation (mu_s*N_a/v_eps at N_a={load:.4g} N, "
              f"v_eps={p.v_eps:g} m/s)"] = (p.mu_s * load / p.v_eps * f["radius"] ** 2
                                            * (bushing.ring_inverse_inertia(p) + spin))
    return rates


def amb_rates(p: Params, point_mobility: float, laws: tuple, where: str = "",
              on: str = "the journal") -> dict:
    """The fastest rates of one AMB station on a point of mobility ``point_mobility`` (1/kg):
    the pd gains as a spring and a damper, the magnetic actuator's current loop and negative
    stiffness."""
    rates = {}
    if "pd" in laws:
        rates[f"{where}pd gains (pd_P={p.pd_P:g} N/m, pd_D={p.pd_D:g} N s/m on {on})"] = max(
            math.sqrt(p.pd_P * point_mobility), p.pd_D * point_mobility)
    if p.actuator == "magnetic" and any(law != "none" for law in laws):
        rates[f"{where}current loop (amb_bandwidth_hz={p.amb_bandwidth_hz:g} Hz)"] = (
            2 * math.pi * p.amb_bandwidth_hz)
        rates[f"{where}magnet negative stiffness (k_s = amb_capacity/amb_gap = "
              f"{p.amb_capacity / p.amb_gap:g} N/m)"] = math.sqrt(
                  2 * p.amb_capacity / p.amb_gap * point_mobility)
    return rates


def _limit(rates: dict) -> tuple[float, str]:
    element = max(rates, key=rates.get)
    rate = rates[element]
    return (RK4_STABILITY_RADIUS / rate if rate > 0 else math.inf), element


def structure_stability_limit(s: S.Structure, force: float = 0.0, laws: tuple = (),
                              stick_treated: bool = False) -> tuple[float, str]:
    """Largest RK4 step (s) that the stiffest element of rotor structure ``s`` allows, and that
    element's description.

    Each element's fastest rate (rad/s or 1/s) is estimated from its stiffness or damping and
    the mobility of the point it acts on: every station's, at a contact load of the rotor's
    whole weight plus fm (friction counts as a damper of slope mu_s N / v_eps on the slip's
    effective mass, D3; with ``pd`` among ``laws`` its gains count as a spring and a damper,
    and with the magnetic actuator its current loop 2 pi B and negative stiffness k_s); the
    structure's own fastest mode, damping rate and nutation at the drop's spin; the torsion.
    The limit is 2.78 / fastest rate. A sustained whirl presses far harder than the static
    load, so :func:`rotordrop.simulate` checks the step again at the largest sustained contact
    force it met and warns when the friction may have chattered. ``stick_treated``: the
    adaptive solver's semi-implicit stick treatment (stick_tau > 0) relaxes the touch-down
    bearings' radial friction, whose slope then sets no step (their faces' it does not
    treat)."""
    weight = abs(float(s.translation[0] @ s.gravity))  # the virtual work of a unit X shift
    rates = {}
    for st in s.tdb:
        point = float(np.linalg.eigvalsh(s.point_mobility(st.rows)).max())
        station = tdb_rates(st.params, point, S.slip_mobility(s, st), weight + force,
                            f"tdb.{st.name} ")
        rates.update({element: rate for element, rate in station.items()
                      if not (stick_treated and RADIAL_FRICTION in element)})
    for st in s.amb:
        point = float(np.linalg.eigvalsh(s.point_mobility(st.rows)).max())
        rates.update(amb_rates(st.params, point, laws, f"amb.{st.name} ", "its plane"))
    if s.axial:
        rates.update(face_rates(s))
    for st in s.linear:
        point = float(np.linalg.eigvalsh(s.point_mobility(st.rows)).max())
        k_max = max(float(np.abs(np.linalg.eigvals(k)).max()) for k in st.K)
        c_max = max(float(np.abs(np.linalg.eigvals(c)).max()) for c in st.C)
        rates[f"linear.{st.name} stiffness (up to {k_max:.3g} N/m)"] = math.sqrt(k_max * point)
        rates[f"linear.{st.name} damping (up to {c_max:.3g} N s/m)"] = c_max * point
    minv = np.linalg.inv(s.M)
    stiff = np.abs(np.linalg.eigvals(minv @ s.K)).max(initial=0.0)
    damp = np.abs(np.linalg.eigvals(minv @ s.C)).max(initial=0.0)
    gyro = np.abs(np.linalg.eigvals(minv @ s.G)).max(initial=0.0) * abs(s.omega0)
    rates[f"structure stiffness (fastest mode {math.sqrt(stiff) / (2 * math.pi):.4g} Hz)"] = (
        math.sqrt(stiff))
    rates["structure damping"] = damp
    rates[f"gyroscopic coupling at omega0={s.omega0:g} rad/s"] = gyro
    torsion = np.abs(np.linalg.eigvals(np.linalg.solve(s.J, s.Kp))).max(initial=0.0)
    rates["shaft torsion"] = math.sqrt(torsion)
    return _limit(rates)


# --- metrics ------------------------------------------------------------------------------------
def contact_metrics(m: np.ndarray, windows: np.ndarray, impulse: float, t_end: float,
                    criteria: F.FormCriteria, window_s: float, p: Params, mobility: float,
                    dt: float, adaptive: bool) -> dict:
    """The metrics of one touch-down bearing from its accumulators: the JSON keys of
    ``rotordrop simulate`` that describe a contact (the run's top-level keys are those of its
    worst station), with its friction-chatter warning if any."""
    labels = F.classify_windows(windows, criteria, p.clearance)
    timeline = F.stretches(labels, window_s, t_end)
    summary = F.summarise(timeline, criteria)
    samples = m[K.M_SAMPLES]
    # the adaptive solver's error control keeps its steps within their stability: no chatter
    chatter = 0 if adaptive else int(m[K.M_CHATTER_STEPS])
    warnings = []
    if chatter:
        n_crit = RK4_STABILITY_RADIUS * p.v_eps / (p.mu_s * mobility * dt)
        warnings.append(
            f"dt={dt:g} s is beyond RK4's stability limit of the friction law in {chatter} "
            f"steps ({100 * chatter / max(1, m[K.M_CONTACT_STEPS]):.2g} % of the contact): "
            f"sticking (|slip| < v_eps={p.v_eps:g} m/s) under N > {n_crit:.4g} N, where the "
            "friction chatters; compare with a smaller dt or a larger v_eps")
    return {
        "max_radial_force_N": float(m[K.M_MAXN]),
        "max_radial_force_time_s": float(m[K.M_TMAXN]),
        "mean_radial_force_N": float(impulse / t_end) if t_end > 0 else 0.0,
        "max_penetration_m": float(max(m[K.M_MAXDELTA], 0.0)),
        "max_penetration_time_s": float(m[K.M_TMAXDELTA]),
        "first_contact_s": float(m[K.M_TFIRST]) if m[K.M_TFIRST] >= 0 else None,
        "contact_fraction": float(m[K.M_CONTACT_STEPS] / samples) if samples else 0.0,
        "contact_onsets": int(m[K.M_ONSETS]),
        "backward_whirl_revolutions": float(m[K.M_BACK_REVS]),
        "forward_whirl_revolutions": float(m[K.M_FWD_REVS]),
        "net_contact_angle_rad": float(m[K.M_THETA]),
        "response_form": summary["response_form"],
        "dominant_form": summary["dominant_form"],
        "forms": timeline,
        "form_time_s": summary["form_time_s"],
        "longest_stretch_s": summary["longest_stretch_s"],
        "backward_whirl_s": summary["backward_whirl_s"],
        "sustained_backward_whirl": summary["sustained_backward_whirl"],
        "bouncing_stops_s": summary["bouncing_stops_s"],
        "impacts": int(m[K.M_IMPACTS]),
        "friction_chatter_steps": chatter,
        "warnings": warnings,
        "invariants": {
            "min_N_in_contact_N": float(m[K.M_MINN]) if math.isfinite(m[K.M_MINN]) else None,
            "max_N_out_of_contact_N": float(m[K.M_MAXN_FREE]),
            "max_friction_excess_N": (float(m[K.M_FRICTION_EXCESS])
                                      if math.isfinite(m[K.M_FRICTION_EXCESS]) else None),
            "min_friction_power_W": (float(m[K.M_MIN_FRICTION_POWER])
                                     if math.isfinite(m[K.M_MIN_FRICTION_POWER]) else None),
        },
    }


def gap_metrics(m: np.ndarray, clearance: float) -> dict:
    """A watched clearance's keys from its accumulator (``m``, NM layout): the smallest
    clearance left (m; negative past it) and the first time it was passed (s; None: never)."""
    first = float(m[K.M_GAP_FIRST_RUB])
    return {"min_clearance_m": float(clearance - math.sqrt(max(m[K.M_GAP_MAX_R2], 0.0))),
            "first_rub_s": first if first >= 0.0 else None}


def amb_metrics(ma: np.ndarray, samples: float) -> dict:
    """The AMB keys of one station's accumulator (``ma``, NM layout)."""
    return {"max_amb_force_N": float(math.sqrt(max(ma[K.M_MAX_AMB_F], 0.0))),
            "max_control_current_A": float(max(ma[K.M_MAX_I], 0.0)),
            "amb_saturated_fraction": float(ma[K.M_CLIPPED_STEPS] / samples) if samples
            else 0.0}


def worst_station(stations: dict) -> str:
    """The station whose drop is worst: the most severe response form, then the longest
    backward whirl, then the largest radial force."""
    return max(stations, key=lambda name: (SEVERITY[stations[name]["response_form"]],
                                           stations[name]["backward_whirl_s"],
                                           stations[name]["max_radial_force_N"]))


def energy_audit(start: np.ndarray, end: np.ndarray, terms: tuple, dissipated: dict,
                 work: dict) -> dict:
    """The energy balance of a run: mechanical energy by term at the start and the end (J),
    what each element dissipated and each source did, and the residual."""
    total_dissipated = sum(dissipated.values())
    total_work = sum(work.values())
    residual = float(end.sum() + total_dissipated - total_work - start.sum())
    flow = total_dissipated + sum(abs(v) for v in work.values())
    return {
        "initial_J": {n + "_J": float(v) for n, v in zip(terms, start)},
        "final_J": {n + "_J": float(v) for n, v in zip(terms, end)},
        "initial_mechanical_J": float(start.sum()),
        "final_mechanical_J": float(end.sum()),
        "dissipated_J": dissipated,
        "external_work_J": work,
        "total_dissipated_J": total_dissipated,
        "total_external_work_J": total_work,
        "residual_J": residual,
        "flow_J": flow,
        "relative_residual": residual / flow if flow > 0 else 0.0,
    }


# --- the drivers --------------------------------------------------------------------------------
def record_names(s) -> tuple[tuple, dict]:
    """The names of a recorded row's columns for structure ``s`` (time, the engine's states,
    each station's auxiliary values: ``tdb.A.N``, ``amb.A.fx``, ...) and their units, by name."""
    state, units = S.state_names(s)
    names = ["time"] + state
    unit = ["s"] + units
    for st in s.tdb:
        names += [f"tdb.{st.name}.{a}" for a in AUX_NAMES]
        unit += list(AUX_UNITS)
    for st in s.amb:
        names += [f"amb.{st.name}.{a}" for a in AUX_NAMES]
        unit += list(AUX_UNITS)
    return tuple(names), dict(zip(names, unit))


class StructureDriver:
    """Any rotor as a structure with stations (:mod:`rotordrop.kernels.structure`,
    ``rk4.integrate_structure_chunk``, ``dopri_structure``)."""

    def __init__(self, run, force: float, impact_capacity: int):
        s = run.structure
        self.run = run
        self.s = s
        self.lay = S.Layout.of(s)
        lay = self.lay
        self.qf, self.qi, self.qs = S.prepare(
            s, run.control, force, run.then, run.switch_auto,
            run.solver.stick_tau if run.solver.adaptive else 0.0)
        self.qs0 = self.qs.copy()   # thermal = on changes the stations' clearance and N0
        # the straight-line code's rotor (the paper's) takes the integrators' pattern entries
        self.pattern = bool(self.qi[K.SI_PATTERN])
        self.growth_work = 0.0
        self.y0 = S.initial_state(s)
        self.ny = lay.ny
        self.n_stations = lay.nt + lay.na
        self.nrec = 1 + lay.ny + self.n_stations * K.NAUX
        self.records = record_array(run.records, self.nrec)
        self.mt = np.array([K.initial_metrics() for _ in range(lay.nt)])
        # each AMB station's accumulator, then each watched gap's, then each face station's
        rows = lay.na + len(s.gaps) + lay.nf
        self.ma = np.array([K.initial_metrics() for _ in range(rows)]).reshape(rows, K.NM)
        self.mg = K.initial_metrics()
        self.mg[K.M_MAX_TILT2] = 0.0
        if run.then is not None and not run.switch_auto:
            self.mg[K.M_SWITCH_T] = run.switch_at
        n_windows = -(-run.steps // run.steps_per_window)
        self.windows = np.zeros((lay.nt, n_windows, K.NWIN))
        self.impacts = np.zeros((lay.nt, impact_capacity // max(1, lay.nt), K.NIMP))
        self.aux = np.zeros((4, self.n_stations, K.NAUX))
        self.scr = np.zeros(lay.nscratch)
        self.trig = np.zeros((2, lay.m, 2))
        self.stations = tuple(st.name for st in s.tdb)
        self.names, self.units = record_names(s)

    # RK4
    def rk4(self, y, step0: int, n: int):
        return self._chunk(y, step0, n, False)

    def rk4_finish(self, y, n_total: int) -> int:
        # the closing sample by the chunk kernel itself (no steps): its right-hand side is the
        # loop's, compiled once
        return self._chunk(y, n_total, 0, True)[0]

    def _chunk(self, y, step0: int, n: int, closing: bool):
        run = self.run
        if not hasattr(self, "_work"):
            self._work = np.zeros((6, self.ny))
        chunk = K.integrate_pattern_chunk if self.pattern else K.integrate_structure_chunk
        return chunk(y, self.qf, self.qi, self.qs, run.dt, step0, n, run.record_every,
                     self.records, self.mt, self.ma, self.mg, self.windows,
                     run.steps_per_window, self.impacts, self._work, self.aux[:2], self.scr,
                     self.trig, closing)

    # adaptive
    def adaptive(self, y, t_stop: float, t_end: float, tol, st) -> int:
        run = self.run
        if not hasattr(self, "_work_dp"):
            self._work_dp = np.zeros((11, self.ny))
            self._ev = np.zeros((3, max(1, self.lay.nt + self.lay.nf)))
        integrate = (K.integrate_pattern_adaptive if self.pattern
                     else K.integrate_structure_adaptive)
        return integrate(
            y, self.qf, self.qi, self.qs, t_stop, t_end, tol, run.solver.max_step, run.dt,
            run.record_every * run.dt, self.records, self.mt, self.ma, self.mg, self.windows,
            run.steps_per_window * run.dt, self.impacts, self._work_dp, self.aux, self.scr,
            self.trig, self._ev, st)

    def adaptive_finish(self, y, t: float, st) -> int:
        run = self.run
        return K.finish_structure_adaptive(y, self.qf, self.qi, self.qs, t, run.dt,
                                           run.record_every * run.dt, self.records, self.mt,
                                           self.ma, self.mg, self.windows, self.impacts,
                                           self.aux, self.scr, self.trig, st)

    # results
    def station_impacts(self) -> dict:
        cap = self.impacts.shape[1]
        return {name: self.impacts[i, :min(int(self.mt[i, K.M_IMPACTS]), cap)]
                for i, name in enumerate(self.stations)}

    def trimmed_impacts(self) -> np.ndarray:
        """Every station's impacts in one array, in time order (for the recording's
        markers, the report's figures)."""
        parts = list(self.station_impacts().values())
        out = np.concatenate(parts) if parts else np.zeros((0, K.NIMP))
        return out[np.argsort(out[:, K.IMP_T_PEAK], kind="stable")]

    def switch_time(self) -> float:
        return self.mg[K.M_SWITCH_T]

    def levitated_since(self) -> float:
        return self.mg[K.M_LEVITATED_SINCE]

    def station_metrics(self, y, t_end: float) -> dict:
        run = self.run
        lay = self.lay
        out = {}
        for i, st in enumerate(self.s.tdb):
            impulse = y[lay.station_quad(i) + K.ST_INT_N]
            out[st.name] = contact_metrics(
                self.mt[i], self.windows[i], impulse, t_end, run.criteria,
                run.steps_per_window * run.dt, st.params, S.slip_mobility(self.s, st), run.dt,
                run.solver.adaptive)
        return out

    def axial_metrics(self, y, t_end: float) -> tuple[dict, dict]:
        """A rotor with faces: each tdb station's axial keys (``max_axial_force_N``,
        ``mean_axial_force_N`` from the face force's impulse, ``first_axial_contact_s``,
        ``axial_contact_fraction``, and the face's sliding heat, J) and the run's least and
        largest Zc (m) and its stations with faces (``face_stations``); ({}, {}) for a rotor
        without faces."""
        if not self.lay.nf:
            return {}, {}
        lay = self.lay
        first_face = lay.na + len(self.s.gaps)
        samples = self.mt[0, K.M_SAMPLES]
        out = {st.name: {"max_axial_force_N": 0.0, "mean_axial_force_N": 0.0,
                         "first_axial_contact_s": None, "axial_contact_fraction": 0.0,
                         "face_heat_J": 0.0} for st in self.s.tdb}
        for k, face in enumerate(self.s.axial["faces"]):
            m = self.ma[first_face + k]
            e = lay.axial_quad() + K.NFQ * k
            first = float(m[K.M_AX_TFIRST])
            out[self.s.tdb[face["station"]].name] = {
                "max_axial_force_N": float(max(m[K.M_AX_MAXN], 0.0)),
                "mean_axial_force_N": float(y[e + K.FQ_INT_NA]) / t_end if t_end > 0 else 0.0,
                "first_axial_contact_s": first if first >= 0.0 else None,
                "axial_contact_fraction": float(m[K.M_AX_STEPS] / samples) if samples else 0.0,
                "face_heat_J": float(y[e + K.FQ_E_SLIDING]),
                "face_slip_work": float(y[e + K.FQ_INT_SLIP])}
        run = {"min_axial_displacement_m": float(self.mg[K.M_AX_ZMIN]),
               "max_axial_displacement_m": float(self.mg[K.M_AX_ZMAX]),
               "face_stations": [self.s.tdb[face["station"]].name
                                 for face in self.s.axial["faces"]]}
        return out, run

    def heat_totals(self, y) -> dict:
        """Each tdb station's totals at state ``y``, integrated with the motion: Miner's sum
        (the ring's revolutions times (P / C)^3, :func:`rotordrop.kernels.thermal.miner_rate`)
        and the friction heat (J) by source."""
        out = {}
        for i, st in enumerate(self.s.tdb):
            e = self.lay.station_quad(i)
            out[st.name] = {"miner": float(y[e + K.ST_INT_MINER]) / (2.0 * math.pi),
                            "slip_work": float(y[e + K.ST_INT_SLIP]),
                            "sliding": float(y[e + K.ST_E_SLIDING]),
                            "rolling": float(y[e + K.ST_E_ROLLING]),
                            "ring_rotation": float(y[e + K.ST_E_RING_ROTATION])}
        return out

    def amb_station_metrics(self) -> dict:
        samples = self.mt[0, K.M_SAMPLES] if len(self.mt) else 0.0
        return {st.name: amb_metrics(self.ma[a], samples) for a, st in enumerate(self.s.amb)}

    def gap_metrics(self) -> dict:
        """Each watched clearance by name: every AMB station's air gap (``amb.NAME``), then
        every ``[[gap]]``."""
        na = self.lay.na
        out = {f"amb.{st.name}": gap_metrics(self.ma[a], st.params.amb_gap)
               for a, st in enumerate(self.s.amb)}
        out.update({g.name: gap_metrics(self.ma[na + i], g.clearance)
                    for i, g in enumerate(self.s.gaps)})
        return out

    def max_tilt(self):
        return float(math.sqrt(self.mg[K.M_MAX_TILT2])) if self.s.tilt is not None else None

    def main_spin(self, y) -> float:
        """The rotor's spin W (rad/s): what ``until_stop`` watches."""
        return float(y[self.lay.npos + self.lay.n + self.s.main_spin])

    def spins(self, y, worst: str | None = None) -> dict:
        """The final spins (rad/s): the rotor's (``final_spin_rad_s``), each spin's by name,
        each station's ring; and, of the station ``worst`` (the run's top-level keys are the
        worst station's), its journal's spin and its ring's, under the paper's keys."""
        lay = self.lay
        w = y[lay.npos + lay.n:lay.npos + lay.n + lay.m]
        out = {"final_spin_rad_s": float(w[self.s.main_spin]),
               "final_spins_rad_s": {name: float(v) for name, v in zip(self.s.spins, w)}}
        out["final_ring_spins_rad_s"] = {
            st.name: float(y[lay.npos + lay.ring + K.NRING * i + K.RG_PB])
            for i, st in enumerate(self.s.tdb)}
        for st in self.s.tdb:
            if st.name == worst:
                out["final_journal_spin_rad_s"] = float(w[st.spin])
                out["final_ring_spin_rad_s"] = out["final_ring_spins_rad_s"][st.name]
        return out

    def set_geometry(self, station: str, clearance: float, preload: float, y) -> None:
        """thermal = on: the clearance (m) and preload N0 (N) of the tdb station named
        ``station`` that the temperatures give, from the state ``y`` on; the contact energy
        this changes at ``y`` is booked as the thermal growth's work."""
        row = [st.name for st in self.s.tdb].index(station)
        before, after = np.zeros(K.NSE), np.zeros(K.NSE)
        K.structure_energy_terms(y, self.qf, self.qi, self.qs, before)
        self.qs[row, K.Q_CLEARANCE] = clearance
        self.qs[row, K.Q_N0] = preload
        K.structure_energy_terms(y, self.qf, self.qi, self.qs, after)
        self.growth_work += float(after.sum() - before.sum())

    def energy(self, y) -> dict:
        lay = self.lay
        start = np.zeros(K.NSE)
        end = np.zeros(K.NSE)
        K.structure_energy_terms(self.y0, self.qf, self.qi, self.qs0, start)
        K.structure_energy_terms(y, self.qf, self.qi, self.qs, end)
        dissipated = {}
        for k, (name, _) in enumerate(self.s.damping):
            dissipated[f"{name}_damping_J"] = float(y[lay.quad + k])
        for k, (name, _) in enumerate(self.s.spin_damping):
            dissipated[f"{name}_damping_J"] = float(y[lay.quad + lay.ne + k])
        work = {}
        # every declared quadrature that is an energy, under its audit key (kernels.layout)
        for station, at, slots in S.quadrature_blocks(self.s):
            for i, slot in enumerate(slots):
                if slot.role == "integral" or (slot.owner == "linear station"
                                               and not self.s.linear):
                    continue
                key = (f"tdb.{station}." if station else "") + slot.audit_key
                (work if slot.role == "work" else dissipated)[key] = float(y[at + i])
        if self.run.params.thermal == "on":
            work["thermal_growth_J"] = self.growth_work
        audit = energy_audit(start, end, STRUCTURE_ENERGY_NAMES, dissipated, work)
        if len(self.s.tdb) == 1:
            # one touch-down bearing (the paper's rotor): its elements answer to the bare names
            # of the 11-DOF results too (sliding_friction_J), as the records do; bare_names
            # lists them, so that nothing counts an element twice
            station = f"tdb.{self.s.tdb[0].name}."
            bare = {name[len(station):]: name for name in dissipated if name.startswith(station)}
            audit["dissipated_J"] = {**dissipated, **{b: dissipated[n] for b, n in bare.items()}}
            audit["bare_names"] = bare
        return audit
