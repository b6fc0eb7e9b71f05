"""Stream a run to a Rerun ``.rrd`` recording, chunk by chunk, with a default layout.

One :class:`RunRecording` per run: its own recording id, application id ``rotordrop``,
recording name = the run's name, and the parameters, control and metrics as recording
properties. :meth:`RunRecording.send_rows` is called by :func:`rotordrop.simulate` after each
kernel chunk; a writer thread sends the new rows with ``send_columns`` (never one ``log`` call a
sample), batched to at least 0.1 s of simulated time, while the kernel, which releases the GIL,
computes the next chunk;
:meth:`RunRecording.close` sends what only the end of a run knows (the peak of every contact
impact as a marker at its exact step, the response-form stretches, the metrics) and closes the
file, also when the run failed or was interrupted.

Entities, all on the timeline ``sim_time`` (positions in micrometres, X down drawn downwards):

=====================  =======================================================================
``/orbit/journal``     journal centre relative to the inner ring (moving point)
``/orbit/journal_stator``  journal centre relative to the stator (bearing) centre
``/orbit/disk``        disk centre relative to the bearing centre
``/orbit/clearance``   the clearance circle (static)
``/orbit/air_gap``     the AMB's nominal air-gap circle, radius s0 (static)
``/orbit/amb_force``   the AMB force as an arrow on the journal, 1 um per N
``/force/contact``     radial force N and friction force F_mu (N)
``/force/amb``         delivered AMB force fx, fy and, with the magnetic actuator, the force the
                       law commands (N; the ideal actuator delivers exactly that)
``/amb/current``       control currents ix, iy and their commands (A; magnetic actuator only)
``/amb/law``           the control law in force (-1 off, 0 none, 1 velocity, 2 whirl, 3 pd)
``/forms/laws``        each change of the law in force (text entries)
``/forms/gaps``        each clearance the rotor passed (an air gap, a ``[[gap]]``), at the
                       step it first did (warnings)
``/force/impacts``     each contact episode's peak N at its step (markers)
``/contact/slip``      slip speed u (m/s)
``/contact/penetration``  penetration delta (um; negative is the gap)
``/spin/rates``        spins of disk, journal and inner ring (rad/s)
``/spin/whirl``        whirl rate of the journal about the bearing centre (rad/s)
``/energy/mechanical`` kinetic, spring and gravity energy by term (J)
``/energy/flows``      energy dissipated by each element and work of each source (J)
``/energy/residual``   energy-balance residual (J)
``/forms``             response-form stretches (text entries)
=====================  =======================================================================
"""

from __future__ import annotations

import math
import os
import queue
import tempfile
import threading
import time
import uuid
from pathlib import Path

import numpy as np

from . import kernels as K
from .compiled import compile_kernels
from .rotors.modal import modal_energies, mode_pairs

UM = 1e6
DEFAULT_INTERVAL_S = 1e-4

ENTITIES = ("/orbit/journal", "/orbit/journal_stator", "/orbit/disk", "/orbit/amb_force",
            "/force/contact", "/force/amb", "/amb/law", "/contact/slip",
            "/contact/penetration", "/spin/rates", "/spin/whirl", "/energy/mechanical",
            "/energy/flows", "/energy/residual")
MAGNETIC_ENTITIES = ("/amb/current",)  # only with actuator = magnetic
# the arrays that RunRecording reads, by the 11-DOF layout's names
PAPER_COLUMNS = ("Xd", "Yd", "Xs", "Ys", "Xb", "Yb", "Xs_dot", "Ys_dot", "psi_d_dot",
                 "psi_s_dot", "psi_b_dot", "i_x", "i_y", "N", "F_mu", "slip", "delta", "fx",
                 "fy", "fx_cmd", "fy_cmd", "ix_cmd", "iy_cmd", "law")


def blueprint():
    """The default layout: the orbit (with the AMB's currents and the text log below it) beside
    stacked forces, slip, spins and energy on ``sim_time``."""
    import rerun.blueprint as rrb
    trail = rrb.VisibleTimeRange("sim_time",
                                 start=rrb.TimeRangeBoundary.cursor_relative(seconds=-0.02),
                                 end=rrb.TimeRangeBoundary.cursor_relative())
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin="/orbit", name="Orbit (um, X down)",
                                  time_ranges=[trail]),
                rrb.TimeSeriesView(origin="/amb", name="AMB currents (A), law in force"),
                rrb.TextLogView(origin="/forms", name="Response forms and laws"),
                row_shares=[4, 1, 1]),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="/force", name="Forces (N)"),
                rrb.TimeSeriesView(origin="/contact", name="Slip (m/s), penetration (um)"),
                rrb.TimeSeriesView(origin="/spin", name="Spins (rad/s)"),
                rrb.TimeSeriesView(origin="/energy", name="Energy (J)"),
                rrb.TimeSeriesView(origin="/heat", name="Heat: temperatures (K), clearance (um)"),
            ),
            column_shares=[2, 3]),
        rrb.TimePanel(timeline="sim_time", expanded=True),
        collapse_panels=False,
    )


def save_blueprint(path) -> Path:
    """Write the default layout as a ``.rbl`` file that ``rerun RUN.rrd LAYOUT.rbl`` opens."""
    import os
    import tempfile
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".rbl", dir=path.parent)
    os.close(fd)
    try:
        blueprint().save("rotordrop", tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)  # atomically: parallel runs may write the same layout
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _times(t: np.ndarray):
    import rerun as rr
    return [rr.TimeColumn("sim_time", duration=np.round(t * 1e9).astype("timedelta64[ns]"))]


def _scalar_values(value):
    """A metric as something AnyValues takes (numbers, strings, bools), or None to skip."""
    if isinstance(value, (bool, int, float, str)):
        return value
    return None


class RunRecording:
    """A Rerun recording of one run, written to ``path`` as the run goes.

    Parameters
    ----------
    path : path-like
        The ``.rrd`` file.
    result : Result
        The run's (still empty) result: name, parameters, control, step.
    interval_s : float
        Simulated time between streamed rows (the traces are decimated to it; the metrics and
        the impact markers are not).
    solver : dict, optional
        For a run of the scipy reference path (:func:`rotordrop.reference.record_reference`):
        its method and tolerances, sent in place of the RK4 step; the rows come thinned
        already.
    """

    def __init__(self, path, result, interval_s: float = DEFAULT_INTERVAL_S,
                 solver: dict | None = None, driver=None):
        self.driver = driver
        # rerun's own log lines on stderr (a failed write prints three): the run reports its
        # outputs' faults itself, in one line; RUST_LOG set by the user is kept
        os.environ.setdefault("RUST_LOG", "off")
        import rerun as rr
        self.rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if solver is None:
            self.stride = max(1, int(round(interval_s / (result.dt * result.record_every))))
            self.interval_s = self.stride * result.dt * result.record_every
            stepping = dict(dt_s=result.dt, record_every=result.record_every)
        else:
            self.stride, self.interval_s, stepping = 1, interval_s, dict(solver)
        self._setup(result)
        self._e0 = None
        self.rows_sent = 0
        self._held: list[np.ndarray] = []   # rows not yet sent (send_rows batches them)
        self.closed = False
        self.failure: str | None = None  # why the file could not be written, once it could not
        # its properties are sent once the file is open (a stream that buffered them before a
        # failed save() drops them); the layout goes with save(), as the file's default
        # blueprint, which is what a viewer given the .rrd alone applies
        self.rec = rr.RecordingStream("rotordrop", recording_id=str(uuid.uuid4()),
                                      send_properties=False)
        try:
            self.rec.save(str(self.path), default_blueprint=self._layout())
            self.rec.send_recording_start_time_nanos(time.time_ns())
            self.rec.send_recording_name(result.name)
            params = result.params.to_dict()
            self.rec.send_property("params", rr.AnyValues(**params))
            self.rec.send_property("run", rr.AnyValues(
                control=result.control, force_N=float(result.force), duration_s=result.duration,
                **stepping, rerun_interval_s=self.interval_s, version=result.version))
            self._static(result)
        except (RuntimeError, OSError) as exc:  # rerun reports a failed write so
            self._fail(exc)
        self._queue: queue.Queue = queue.Queue()
        self._error: BaseException | None = None
        self._writer = threading.Thread(target=self._write_loop, name="rrd-writer",
                                        daemon=True)
        self._writer.start()

    def _setup(self, result) -> None:
        """What the rows' conversion needs: each array's column (by the 11-DOF layout's names,
        which the paper's rotor on the engine answers to), the energy flows' columns and
        names."""
        self.magnetic = result.params.actuator == "magnetic"
        self._col = {name: result.column(name) for name in PAPER_COLUMNS}
        from .rotors.structure import Layout
        lay = Layout.of(self.driver.s)
        self._mechanical_names = [n.replace("_", " ") for n in _structure_energy_names()]
        self._flow_names = structure_flow_names(self.driver.s, lay)
        columns, self._is_work = structure_flow_columns(self.driver.s, lay)
        self._flows = 1 + np.asarray(columns)

    def _layout(self):
        return blueprint()

    def _fail(self, exc: BaseException) -> None:
        """Note why the file cannot be written; nothing more is sent."""
        if self.failure is None:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            if "os error" not in reason:  # rerun's writer thread ended: ask the disk why
                cause = _write_problem(self.path.parent)
                if cause:
                    reason = f"{cause} ({reason})"
            self.failure = f"the recording {self.path} cannot be written: {reason}"

    def _write_loop(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    self._send(*item)
                except BaseException as exc:  # reported by close()
                    self._error = exc

    def _static(self, result) -> None:
        rr = self.rr
        c = result.params.clearance * UM
        angle = np.linspace(0.0, 2.0 * np.pi, 181)
        circle = np.column_stack([c * np.sin(angle), c * np.cos(angle)])
        self.rec.log("/orbit/clearance", rr.LineStrips2D([circle], colors=[(200, 40, 40)]),
                     static=True)
        gap = result.params.amb_gap * UM
        self.rec.log("/orbit/air_gap", rr.LineStrips2D([circle * (gap / c)],
                                                       colors=[(120, 120, 120)]), static=True)
        styles = {
            "/force/contact": (["radial N", "friction F_mu"], [(31, 119, 180), (255, 127, 14)]),
            "/force/amb": (["AMB fx", "AMB fy", "commanded fx", "commanded fy"][
                               :4 if self.magnetic else 2],
                           [(44, 160, 44), (148, 103, 189), (152, 223, 138), (197, 176, 213)][
                               :4 if self.magnetic else 2]),
            "/amb/law": (["law (-1 off, 0 none, 1 velocity, 2 whirl, 3 pd)"], [(0, 0, 0)]),
            "/contact/slip": (["slip u"], [(140, 86, 75)]),
            "/contact/penetration": (["penetration"], [(214, 39, 40)]),
            "/spin/rates": (["disk", "journal", "inner ring"],
                            [(31, 119, 180), (255, 127, 14), (44, 160, 44)]),
            "/spin/whirl": (["whirl rate"], [(214, 39, 40)]),
            "/energy/mechanical": (self._mechanical_names, None),
            "/energy/flows": (self._flow_names, None),
            "/energy/residual": (["residual"], [(0, 0, 0)]),
        }
        if self.magnetic:
            styles["/amb/current"] = (["ix", "iy", "ix command", "iy command"],
                                      [(31, 119, 180), (255, 127, 14), (174, 199, 232),
                                       (255, 187, 120)])
        for entity, (names, colors) in styles.items():
            kwargs = {"names": names}
            if colors:
                kwargs["colors"] = colors
            self.rec.log(entity, rr.SeriesLines(**kwargs), static=True)
        self.rec.log("/force/impacts", rr.SeriesPoints(names=["impact peak"],
                                                       colors=[(214, 39, 40)],
                                                       markers=["circle"], marker_sizes=[2.0]),
                     static=True)
        self.rec.log("/orbit/journal", rr.Points2D.from_fields(colors=[(31, 119, 180)],
                                                                 radii=[3.0]), static=True)
        self.rec.log("/orbit/disk", rr.Points2D.from_fields(colors=[(120, 120, 120)],
                                                              radii=[2.0]), static=True)
        self.rec.log("/orbit/journal_stator", rr.Points2D.from_fields(
            colors=[(44, 160, 44)], radii=[2.0]), static=True)

    # rows are sent in batches of at least this much simulated time: each send_columns costs
    # the file a chunk's overhead an entity, and a run of short chunks (thermal = on's 1 ms
    # blocks, --until-stop's 10 ms) sent one by one made a 1 s recording 21.8 MB instead of 6.1
    BATCH_S = 0.1

    def send_rows(self, result, first: int, end: int) -> None:
        """Send recorded rows [first, end) of ``result.records``, decimated to the interval,
        once they and the rows held before span :attr:`BATCH_S` (:meth:`close` sends the
        rest)."""
        if self.closed or self.failure is not None or self._error is not None:
            return
        start = -(-max(first, self.rows_sent) // self.stride) * self.stride
        if start >= end:
            return
        self._held.append(result.records[start:end:self.stride])
        self.rows_sent = end
        if self._held[-1][-1, K.REC_T] - self._held[0][0, K.REC_T] >= self.BATCH_S * (1 - 1e-9):
            self._flush(result)

    def _flush(self, result) -> None:
        if self._held:
            rows = self._held[0] if len(self._held) == 1 else np.concatenate(self._held)
            self._held = []
            self._queue.put((result, rows))

    def _send(self, result, rows: np.ndarray) -> None:
        rr = self.rr
        send = self.rec.send_columns
        t = rows[:, K.REC_T]
        times = _times(t)

        def col(*names):
            return rows[:, [self._col[n] for n in names]]

        # orbit: view x is horizontal Y, view y is vertical X (down)
        journal = (col("Ys", "Xs") - col("Yb", "Xb")) * UM
        disk = col("Yd", "Xd") * UM
        stator = col("Ys", "Xs") * UM
        send("/orbit/journal", times, rr.Points2D.columns(positions=journal))
        send("/orbit/journal_stator", times, rr.Points2D.columns(positions=stator))
        send("/orbit/disk", times, rr.Points2D.columns(positions=disk))
        send("/orbit/amb_force", times, rr.Arrows2D.columns(origins=journal,
                                                            vectors=col("fy", "fx")))
        send("/force/contact", times, rr.Scalars.columns(scalars=col("N", "F_mu")))
        amb = ("fx", "fy") + (("fx_cmd", "fy_cmd") if self.magnetic else ())
        send("/force/amb", times, rr.Scalars.columns(scalars=col(*amb)))
        if self.magnetic:
            send("/amb/current", times, rr.Scalars.columns(
                scalars=col("i_x", "i_y", "ix_cmd", "iy_cmd")))
        send("/amb/law", times, rr.Scalars.columns(scalars=col("law")[:, 0]))
        send("/contact/slip", times, rr.Scalars.columns(scalars=col("slip")[:, 0]))
        send("/contact/penetration", times, rr.Scalars.columns(scalars=col("delta")[:, 0] * UM))
        send("/spin/rates", times, rr.Scalars.columns(
            scalars=col("psi_d_dot", "psi_s_dot", "psi_b_dot")))
        from .forms import whirl_rate
        whirl = whirl_rate(*col("Xs", "Ys", "Xs_dot", "Ys_dot").T)
        send("/spin/whirl", times, rr.Scalars.columns(scalars=whirl))
        mechanical = self._mechanical(result, rows)
        flows = rows[:, self._flows]
        residual = (mechanical.sum(axis=1) + flows[:, ~self._is_work].sum(axis=1)
                    - flows[:, self._is_work].sum(axis=1) - self._initial_energy(result))
        send("/energy/mechanical", times, rr.Scalars.columns(scalars=mechanical))
        send("/energy/flows", times, rr.Scalars.columns(scalars=flows))
        send("/energy/residual", times, rr.Scalars.columns(scalars=residual))
        self._send_base(times, t)

    def _send_base(self, times, t: np.ndarray) -> None:
        """The base's acceleration a_B (m/s^2; X, Y, Z) at the rows' times, ``/base/accel``,
        where the base moves (:mod:`rotordrop.base_motion`)."""
        # a run's driver carries its plan's rotor; the scipy reference path's has none
        rotor = getattr(getattr(self.driver, "run", None), "rotor", None)
        pulses = getattr(rotor, "base", ())
        if pulses:
            from .base_motion import acceleration
            self.rec.send_columns("/base/accel", times, self.rr.Scalars.columns(
                scalars=acceleration(pulses, t)))

    def _mechanical(self, result, rows: np.ndarray) -> np.ndarray:
        """The mechanical energy terms (J) of ``rows``, shape (len(rows), terms)."""
        d = self.driver
        out = np.zeros((len(rows), K.NSE))
        K.structure_energy_series(np.ascontiguousarray(rows), d.qf, d.qi, d.qs, out)
        return out

    def _initial_energy(self, result) -> float:
        if self._e0 is None:
            d = self.driver
            out = np.zeros(K.NSE)
            K.structure_energy_terms(d.y0, d.qf, d.qi, d.qs0, out)
            self._e0 = float(out.sum())
        return self._e0

    def close(self, result) -> None:
        """Send the impact markers, the form stretches and the metrics, then close the file.
        A write that fails here or before is noted in ``failure``, not raised."""
        if self.closed:
            return
        if self.failure is None and self._error is None:
            self._flush(result)
        self._queue.put(None)
        self._writer.join()
        if self._error is not None:
            self._fail(self._error)
        try:
            if self.failure is None:
                self._send_summary(result)
        except (RuntimeError, OSError) as exc:
            self._fail(exc)
        finally:
            try:
                self.rec.flush()
                self.rec.disconnect()
            except (RuntimeError, OSError) as exc:
                self._fail(exc)
            self.closed = True

    def _send_impacts(self, result) -> None:
        if len(result.impacts):
            t = result.impacts[:, K.IMP_T_PEAK]
            self.rec.send_columns("/force/impacts", _times(t), self.rr.Scalars.columns(
                scalars=result.impacts[:, K.IMP_PEAK]))

    def _send_heat(self, result) -> None:
        """Each touch-down bearing's temperatures, flash temperature and clearance (computed
        once the run is done: rotordrop.thermal)."""
        rr = self.rr
        t = result.time
        every = slice(None, None, self.stride)   # the recording's rows, not every record
        for name, series in result.heat_series.items():
            if len(series["flash_K"]) != len(t):
                continue
            series = {key: value[every] for key, value in series.items()}
            self.rec.log(f"/heat/temperature/{name}", rr.SeriesLines(names=[
                f"{name} journal (K)", f"{name} inner ring (K)", f"{name} outer ring (K)"]),
                static=True)
            self.rec.log(f"/heat/flash/{name}", rr.SeriesLines(
                names=[f"{name} flash temperature (K)"]), static=True)
            self.rec.log(f"/heat/clearance/{name}", rr.SeriesLines(
                names=[f"{name} clearance (um)"]), static=True)
            times = _times(t[every])
            self.rec.send_columns(f"/heat/temperature/{name}", times, rr.Scalars.columns(
                scalars=series["temperatures_K"]))
            self.rec.send_columns(f"/heat/flash/{name}", times, rr.Scalars.columns(
                scalars=series["flash_K"]))
            self.rec.send_columns(f"/heat/clearance/{name}", times, rr.Scalars.columns(
                scalars=series["clearance_m"] * UM))

    def _send_summary(self, result) -> None:
        rr = self.rr
        self._send_impacts(result)
        self._send_heat(result)
        laws = law_changes(result)
        if laws:
            self.rec.send_columns("/forms/laws", _times(np.array([t for t, _ in laws])),
                                  rr.TextLog.columns(text=[f"law in force: {law}"
                                                           for _, law in laws],
                                                     level=["INFO"] * len(laws)))
        rubs = [(g["first_rub_s"], name, g["min_clearance_m"])
                for name, g in (result.metrics.get("gaps") or {}).items()
                if g["first_rub_s"] is not None]
        if rubs:  # a clearance passed without contact: marked at the step it happened
            rubs.sort()
            self.rec.send_columns("/forms/gaps", _times(np.array([t for t, _, _ in rubs])),
                                  rr.TextLog.columns(
                                      text=[f"{name}: the rotor passed this clearance (by "
                                            f"{-least * 1e6:.1f} um at most; no contact "
                                            "modelled there)" for _, name, least in rubs],
                                      level=["WARN"] * len(rubs)))
        forms = result.metrics.get("forms", []) if result.rotor_is_paper else []
        if forms:
            starts = np.array([s["start_s"] for s in forms])
            text = [f"{s['form']} from {s['start_s']:.3f} s to {s['end_s']:.3f} s"
                    for s in forms]
            self.rec.send_columns("/forms", _times(starts),
                                  rr.TextLog.columns(text=text, level=["INFO"] * len(text)))
        metrics = {k: _scalar_values(v) for k, v in result.metrics.items()}
        if metrics.get("switch_at") is not None:
            # a time or "auto": always text, since rerun fixes a property's type per name
            metrics["switch_at"] = str(metrics["switch_at"])
        metrics = {k: v for k, v in metrics.items() if v is not None}
        metrics["relative_energy_residual"] = result.metrics.get("energy", {}).get(
            "relative_residual", float("nan"))
        self.rec.send_property("metrics", rr.AnyValues(**metrics))


def _write_problem(folder: Path) -> str | None:
    """Why a file cannot be written in ``folder`` (OSError's text, e.g. "No space left on
    device"), found by writing 64 KiB there, or None if that works."""
    import tempfile
    try:
        with tempfile.TemporaryFile(dir=folder) as probe:
            probe.write(b"\0" * 65536)
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def law_changes(result) -> list[tuple[float, str]]:
    """(time in s, law) at the start and at each change of the control law in force: the
    outage's end and the switch, from the run's parameters and metrics."""
    from .params import LAW_NAMES
    p = result.params
    off = min(p.amb_off_s, result.duration)
    changes = [(0.0, "off")] if off > 0 else []
    changes.append((off, result.control))
    switch = result.metrics.get("switch_time_s")
    if result.then is not None and switch is not None and switch >= off:
        changes.append((switch, result.then))
    return [(t, LAW_NAMES.get(law, law) if isinstance(law, int) else law) for t, law in changes]



def energy_rows(result, rows: np.ndarray) -> np.ndarray:
    """Mechanical energy terms (J) of a run's recorded rows, shape (len(rows), NSE), as the
    engine's energy audit names them."""
    from .rotors.structure import prepare as prepare_structure
    qf, qi, qs = prepare_structure(result.structure(), result.control, result.force,
                                   result.then)
    compile_kernels(pattern=bool(qi[K.SI_PATTERN]))
    out = np.zeros((rows.shape[0], K.NSE))
    K.structure_energy_series(np.ascontiguousarray(rows), qf, qi, qs, out)
    return out


def structure_magnification(structure) -> float:
    """How much the 3-D view of a rotor's axis magnifies the lateral displacements: the largest
    clearance shown as about 1/30 of the stations' span, rounded down to 1, 2 or 5 times a
    power of ten."""
    zs = [st.z for st in structure.tdb + structure.amb] or [0.0]
    span = max(max(zs) - min(zs), 0.05)
    clearance = max(st.params.clearance for st in structure.tdb)
    raw = span / 30.0 / clearance
    decade = 10.0 ** math.floor(math.log10(raw))
    return max(1.0, max(f * decade for f in (1, 2, 5) if f * decade <= raw))


def structure_blueprint(structure):
    """The layout of a run of any rotor but the paper's kernels: an orbit view per touch-down
    bearing (its clearance circle), the rotor's axis in 3-D through its stations (displacements
    magnified, said so in the view's name), and stacked forces per station, tilt, spins and
    energy on ``sim_time``."""
    import rerun.blueprint as rrb
    trail = rrb.VisibleTimeRange("sim_time",
                                 start=rrb.TimeRangeBoundary.cursor_relative(seconds=-0.02),
                                 end=rrb.TimeRangeBoundary.cursor_relative())
    mag = structure_magnification(structure)
    modal = structure.kind == "modal" and structure.extras.get("modal")
    series = [rrb.TimeSeriesView(origin="/force", name="Forces per station (N)"),
              rrb.TimeSeriesView(origin="/tilt", name="Tilt (rad)"),
              rrb.TimeSeriesView(origin="/spin", name="Spins (rad/s)"),
              rrb.TimeSeriesView(origin="/energy", name="Energy (J)"),
              rrb.TimeSeriesView(origin="/heat", name="Heat: temperatures (K), clearance (um)")]
    if modal:
        series.insert(1, rrb.TimeSeriesView(origin="/modes/energy",
                                            name="Energy of each mode pair (J)"))
    if structure.axial:
        series.insert(1, rrb.TimeSeriesView(origin="/axial", name="Axial: Zc and the rings' "
                                            "Zb (um)"))
    if structure.base:
        series.insert(0, rrb.TimeSeriesView(origin="/base", name="The base's acceleration "
                                            "a_B (m/s^2: X, Y, Z)"))
    shaft = "Deflected shaft along its nodes" if modal else "Rotor axis"
    orbits = [rrb.Spatial2DView(origin=f"/orbit/{st.name}", name=f"TDB {st.name} orbit (um, X "
                                f"down)", time_ranges=[trail]) for st in structure.tdb]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Horizontal(*orbits),
                rrb.Spatial3DView(origin="/axis", name=f"{shaft} ("
                                  + ("displacements" if structure.axial else
                                     "lateral displacements")
                                  + f" x{mag:g}; z along the spin)"),
                rrb.TextLogView(origin="/forms", name="Response forms and laws"),
                row_shares=[3, 3, 1]),
            rrb.Vertical(*series),
            column_shares=[2, 3]),
        rrb.TimePanel(timeline="sim_time", expanded=True),
        collapse_panels=False,
    )


def save_structure_blueprint(path, structure) -> Path:
    """Write :func:`structure_blueprint` as a ``.rbl`` file (atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".rbl", dir=path.parent)
    os.close(fd)
    try:
        structure_blueprint(structure).save("rotordrop", tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def layout_name(paper: bool, rotor: str) -> str:
    """The layout file beside a run's recording: ``rotordrop.rbl`` for the paper's kernels,
    ``rotordrop-ROTOR.rbl`` for any other rotor (its stations differ)."""
    return "rotordrop.rbl" if paper else f"rotordrop-{rotor}.rbl"


class StructureRecording(RunRecording):
    """A Rerun recording of a run of the structure engine (any rotor).

    Entities, on ``sim_time``: per touch-down bearing ``/orbit/NAME/journal`` (journal relative
    to its ring, um, with ``/orbit/NAME/clearance``), ``/force/NAME`` (radial N, F_mu),
    ``/force/impacts/NAME`` (each episode's peak), ``/contact/NAME`` (slip, penetration in um);
    per AMB ``/force/amb/NAME`` (fx, fy and, magnetic, the commands) and ``/amb/current/NAME``;
    ``/amb/law``; ``/tilt`` (a, b and |(a, b)|, rad); ``/axis`` the rotor's axis as a 3-D line
    through its stations, displacements magnified (``/axis/stations`` their points);
    ``/spin/rates``; ``/energy/mechanical``, ``/energy/flows``, ``/energy/residual``;
    ``/forms/NAME`` and ``/forms/laws``. A flexible (modal) rotor's ``/axis/line`` is its
    deflected shaft through every node, and ``/modes/energy`` and ``/modes/amplitude`` give
    each mode pair's energy (J) and amplitude |(u, v)| (kg^0.5 m).
    """

    def __init__(self, path, result, interval_s: float = DEFAULT_INTERVAL_S, driver=None):
        super().__init__(path, result, interval_s, driver=driver)

    def _setup(self, result) -> None:
        from .rotors.structure import Layout
        d = self.driver
        self.s = d.s
        self.lay = Layout.of(d.s)
        self.magnetic = any(st.params.actuator == "magnetic" for st in d.s.amb)
        self.mag = structure_magnification(d.s)
        zs = [st.z for st in d.s.tdb + d.s.amb]
        self.axis_z = np.array(sorted(set(zs + [min(zs) - 0.02, max(zs) + 0.02])))
        if d.s.kind == "paper":  # one plane: the disk and the journal
            self.axis_z = np.array([0.0, 0.05])
        if d.s.kind == "modal":  # the shaft along its nodes
            self.axis_z = np.asarray(d.s.extras["node_z"])
        self.modes = (mode_pairs(d.s) if d.s.kind == "modal" and d.s.extras.get("modal")
                      else [])

    def _layout(self):
        return structure_blueprint(self.s)

    def _static(self, result) -> None:
        rr = self.rr
        angle = np.linspace(0.0, 2.0 * np.pi, 181)
        for st in self.s.tdb:
            c = st.params.clearance * UM
            circle = np.column_stack([c * np.sin(angle), c * np.cos(angle)])
            self.rec.log(f"/orbit/{st.name}/clearance",
                         rr.LineStrips2D([circle], colors=[(200, 40, 40)]), static=True)
            self.rec.log(f"/orbit/{st.name}/journal",
                         rr.Points2D.from_fields(colors=[(31, 119, 180)], radii=[3.0]),
                         static=True)
            self.rec.log(f"/force/{st.name}", rr.SeriesLines(
                names=[f"{st.name} radial N", f"{st.name} friction F_mu"]), static=True)
            self.rec.log(f"/force/impacts/{st.name}", rr.SeriesPoints(
                names=[f"{st.name} impact peak"], markers=["circle"], marker_sizes=[2.0]),
                static=True)
            self.rec.log(f"/contact/{st.name}", rr.SeriesLines(
                names=[f"{st.name} slip (m/s)", f"{st.name} penetration (um)"]), static=True)
        for st in self.s.amb:
            names = [f"{st.name} AMB fx", f"{st.name} AMB fy"]
            if self.magnetic:
                names += [f"{st.name} commanded fx", f"{st.name} commanded fy"]
                self.rec.log(f"/amb/current/{st.name}", rr.SeriesLines(
                    names=[f"{st.name} ix", f"{st.name} iy", f"{st.name} ix command",
                           f"{st.name} iy command"]), static=True)
            self.rec.log(f"/force/amb/{st.name}", rr.SeriesLines(names=names), static=True)
        self.rec.log("/amb/law", rr.SeriesLines(
            names=["law (-1 off, 0 none, 1 velocity, 2 whirl, 3 pd)"], colors=[(0, 0, 0)]),
            static=True)
        self.rec.log("/tilt", rr.SeriesLines(names=["a = dX/dz", "b = dY/dz", "|(a, b)|"]),
                     static=True)
        self.rec.log("/spin/rates", rr.SeriesLines(
            names=list(self.s.spins) + [f"ring {st.name}" for st in self.s.tdb]), static=True)
        self.rec.log("/energy/mechanical", rr.SeriesLines(names=[
            n.replace("_", " ") for n in _structure_energy_names()]), static=True)
        self.rec.log("/energy/flows",
                     rr.SeriesLines(names=structure_flow_names(self.s, self.lay)), static=True)
        self.rec.log("/energy/residual", rr.SeriesLines(names=["residual"], colors=[(0, 0, 0)]),
                     static=True)
        if self.lay.nf:
            self.rec.log("/axial/position", rr.SeriesLines(names=["Zc (um)"] + [
                f"{self.s.tdb[f['station']].name} ring Zb (um)"
                for f in self.s.axial["faces"]]), static=True)
            for face in self.s.axial["faces"]:
                name = self.s.tdb[face["station"]].name
                self.rec.log(f"/force/axial/{name}", rr.SeriesLines(
                    names=[f"{name} face N_a"]), static=True)
        if self.modes:
            self.rec.log("/modes/energy", rr.SeriesLines(names=[
                f"{m['kind']} {m['frequency_hz']:.4g} Hz" for m in self.modes]), static=True)
            self.rec.log("/modes/amplitude", rr.SeriesLines(names=[
                f"{m['kind']} {m['frequency_hz']:.4g} Hz |(u, v)|" for m in self.modes]),
                static=True)
        # the stations along the axis and the clearance at each tdb, magnified, for scale
        for st in self.s.tdb:
            c = st.params.clearance * self.mag
            ring = np.column_stack([c * np.sin(angle) + st.offset[1] * self.mag,
                                    c * np.cos(angle) - st.offset[0] * self.mag,
                                    np.full_like(angle, st.z)])
            self.rec.log(f"/axis/clearance/{st.name}", rr.LineStrips3D([ring],
                                                                       colors=[(200, 40, 40)]),
                         static=True)

    def _axis_points(self, q: np.ndarray, zc: np.ndarray | None = None) -> np.ndarray:
        """The axis's (view x = Y, view y = X down, z) at ``axis_z``, shape (rows, k, 3), the
        displacements magnified: the rigid rotor's line X + z a, or the stations' points; a
        rotor with faces moved along z by its Zc, magnified alike."""
        s = self.s
        if s.kind == "modal":
            rows = s.extras["node_rows"]
            x, yy = q @ rows[:, 0, :].T, q @ rows[:, 1, :].T
        elif s.kind == "rigid":
            x = q[:, 0:1] + q[:, 2:3] * self.axis_z[None, :]
            yy = q[:, 1:2] + q[:, 3:4] * self.axis_z[None, :]
        else:  # the paper's: the disk and the journal
            x = np.column_stack([q @ s.disk_point[0], q @ s.tdb[0].rows[0]])
            yy = np.column_stack([q @ s.disk_point[1], q @ s.tdb[0].rows[1]])
        z = np.broadcast_to(self.axis_z, x.shape)
        if zc is not None:
            z = z + zc[:, None] * self.mag
        return np.stack([yy * self.mag, -x * self.mag, z], axis=-1)

    def _send(self, result, rows: np.ndarray) -> None:
        rr = self.rr
        send = self.rec.send_columns
        lay = self.lay
        d = self.driver
        t = rows[:, 0]
        times = _times(t)
        y = rows[:, 1:1 + lay.ny]
        aux = rows[:, 1 + lay.ny:].reshape(len(rows), d.n_stations, K.NAUX)
        q = y[:, :lay.n]
        for i, st in enumerate(self.s.tdb):
            b = lay.ring + K.NRING * i
            x = q @ st.rows[0]
            yy = q @ st.rows[1]
            journal = np.column_stack([yy - y[:, b + K.RG_YB], x - y[:, b + K.RG_XB]]) * UM
            send(f"/orbit/{st.name}/journal", times, rr.Points2D.columns(positions=journal))
            send(f"/force/{st.name}", times, rr.Scalars.columns(
                scalars=aux[:, i, [K.A_N, K.A_FMU]]))
            send(f"/contact/{st.name}", times, rr.Scalars.columns(scalars=np.column_stack(
                [aux[:, i, K.A_SLIP], aux[:, i, K.A_DELTA] * UM])))
        for a, st in enumerate(self.s.amb):
            row = aux[:, lay.nt + a]
            columns = [K.A_FX, K.A_FY] + ([K.A_FCX, K.A_FCY] if self.magnetic else [])
            send(f"/force/amb/{st.name}", times, rr.Scalars.columns(scalars=row[:, columns]))
            if self.magnetic:
                c = lay.current + 2 * a
                send(f"/amb/current/{st.name}", times, rr.Scalars.columns(scalars=np.column_stack(
                    [y[:, c], y[:, c + 1], row[:, K.A_ICX], row[:, K.A_ICY]])))
        law = aux[:, 0, K.A_LAW]
        send("/amb/law", times, rr.Scalars.columns(scalars=law))
        if self.s.tilt is not None:
            ta = q @ self.s.tilt[0]
            tb = q @ self.s.tilt[1]
        else:
            ta = tb = np.zeros(len(rows))
        send("/tilt", times, rr.Scalars.columns(scalars=np.column_stack(
            [ta, tb, np.hypot(ta, tb)])))
        spins = y[:, lay.npos + lay.n:lay.npos + lay.n + lay.m]
        rings = [y[:, lay.npos + lay.ring + K.NRING * i + K.RG_PB] for i in range(lay.nt)]
        send("/spin/rates", times, rr.Scalars.columns(scalars=np.column_stack([spins, *rings])))
        if lay.nf:  # the axial direction: Zc and each face station's ring, its face's force
            ax = lay.axial
            send("/axial/position", times, rr.Scalars.columns(
                scalars=y[:, ax:ax + 1 + lay.nf] * UM))
            forces = np.zeros((len(rows), lay.nf))
            K.structure_face_series(np.ascontiguousarray(rows), d.qf, d.qi, forces)
            for k, face in enumerate(self.s.axial["faces"]):
                send(f"/force/axial/{self.s.tdb[face['station']].name}", times,
                     rr.Scalars.columns(scalars=forces[:, k]))
        strips = self._axis_points(q, y[:, lay.axial] if lay.nf else None)
        send("/axis/line", times, rr.LineStrips3D.columns(strips=list(strips)).partition(
            lengths=[1] * len(rows)))
        mechanical = np.zeros((len(rows), K.NSE))
        K.structure_energy_series(np.ascontiguousarray(rows), d.qf, d.qi, d.qs, mechanical)
        columns, is_work = structure_flow_columns(self.s, lay)
        flows = y[:, columns]
        dissipation = flows[:, ~is_work].sum(axis=1)
        works = flows[:, is_work].sum(axis=1)
        residual = mechanical.sum(axis=1) + dissipation - works - self._initial_energy(result)
        send("/energy/mechanical", times, rr.Scalars.columns(scalars=mechanical))
        send("/energy/flows", times, rr.Scalars.columns(scalars=flows))
        send("/energy/residual", times, rr.Scalars.columns(scalars=residual))
        self._send_base(times, t)
        if self.modes:
            qdot = y[:, lay.npos:lay.npos + lay.n]
            send("/modes/energy", times, rr.Scalars.columns(
                scalars=modal_energies(self.s, q, qdot)))
            r = lay.n // 2
            send("/modes/amplitude", times, rr.Scalars.columns(
                scalars=np.hypot(q[:, :r], q[:, r:])))

    def _initial_energy(self, result) -> float:
        if self._e0 is None:
            out = np.zeros(K.NSE)
            d = self.driver
            K.structure_energy_terms(d.y0, d.qf, d.qi, d.qs, out)
            self._e0 = float(out.sum())
        return self._e0

    def _send_impacts(self, result) -> None:
        for name, impacts in result.station_impacts.items():
            if len(impacts):
                self.rec.send_columns(f"/force/impacts/{name}", _times(impacts[:, K.IMP_T_PEAK]),
                                      self.rr.Scalars.columns(scalars=impacts[:, K.IMP_PEAK]))
        for name, station in result.metrics.get("stations", {}).items():
            forms = station.get("forms", [])
            if forms:
                text = [f"TDB {name}: {s['form']} from {s['start_s']:.3f} s to "
                        f"{s['end_s']:.3f} s" for s in forms]
                self.rec.send_columns(f"/forms/{name}", _times(np.array([s["start_s"] for s in
                                                                         forms])),
                                      self.rr.TextLog.columns(text=text,
                                                              level=["INFO"] * len(text)))


def structure_flow_names(s, lay) -> list[str]:
    """The names of a structure's energy flows (every damping element's, then every declared
    quadrature that is an energy: not the impulses, Miner's sums and integrals of N |u|), in
    the order of :func:`structure_flow_columns`."""
    from .rotors.structure import quadrature_blocks
    names = [f"{n} damping" for n, _ in s.damping]
    names += [f"{n} damping" for n, _ in s.spin_damping]
    return names + [(f"{station} " if station else "") + slot.label
                    for station, _, slots in quadrature_blocks(s)
                    for slot in slots if slot.role != "integral"]


def structure_flow_columns(s, lay) -> tuple[list, np.ndarray]:
    """The state's columns of a structure's energy flows and which of them are works, in the
    order of :func:`structure_flow_names`."""
    from .rotors.structure import quadrature_blocks
    columns = list(range(lay.quad, lay.quad + lay.ne + lay.nes))
    works = [False] * len(columns)
    for _, start, slots in quadrature_blocks(s):
        for i, slot in enumerate(slots):
            if slot.role != "integral":
                columns.append(start + i)
                works.append(slot.role == "work")
    return columns, np.array(works, dtype=bool)


def _structure_energy_names():
    from .drivers import STRUCTURE_ENERGY_NAMES
    return STRUCTURE_ENERGY_NAMES


def open_recording(path, result, interval_s: float = DEFAULT_INTERVAL_S, driver=None):
    """The recording of a run: :class:`RunRecording` (the paper's one plane, its entities by
    the names the issues gave them) for the paper's rotor, :class:`StructureRecording` for any
    other."""
    if result.rotor_is_paper:
        return RunRecording(path, result, interval_s, driver=driver)
    return StructureRecording(path, result, interval_s, driver)
