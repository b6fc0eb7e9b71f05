"""The shipped ball sets (``catalogue.toml``, every number with its public source), a bearing
file, and what ``rotordrop bearing show`` prints and writes.

A bearing file is TOML with the ball-set keys of :mod:`rotordrop.bearings.ballset` at its top
level, optionally ``bearing = NAME`` to start from a shipped one (any key given beside it wins)
and ``designation`` (a label).
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path

from ..errors import ParameterError
from ..io import read_toml
from .ballset import BALL_KEYS, KEYS

CATALOGUE = Path(__file__).with_name("catalogue.toml")
# what an entry holds beside the ball set's keys
_LABELS = ("designation", "published")


def _catalogue() -> dict:
    return read_toml(CATALOGUE, "the shipped catalogue")


def names() -> tuple[str, ...]:
    """The shipped bearings' names."""
    return tuple(_catalogue())


def _entry(name: str) -> dict:
    table = _catalogue()
    if name not in table:
        near = difflib.get_close_matches(name, list(table), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise ParameterError(f"bearing {name!r} is not shipped{hint}: one of "
                             f"{', '.join(table)}, or a bearing file (.toml)")
    return dict(table[name])


def parse_value(key: str, text) -> float | int:
    """A ball-set key's value from text (``--set KEY=VALUE``): Z a whole number, the rest
    numbers."""
    if key not in KEYS:
        near = difflib.get_close_matches(key, KEYS, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise ParameterError(f"parameter {key!r} is not a ball-set key{hint}: one of "
                             f"{', '.join(KEYS)}")
    if not isinstance(text, str):
        return text
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"parameter {key}={text!r} is not allowed: a number") from None
    if key == "Z":
        if not (math.isfinite(value) and value == int(value)):
            raise ParameterError(f"parameter Z={text!r} is not allowed: a whole number of "
                                 "balls >= 3")
        return int(value)
    return value


def load_bearing(source: str, values: dict | None = None) -> tuple[BallSet, dict]:
    """The ball set named ``source`` (a shipped name or a bearing file) with ``values``
    (key: value or text) over it, and its provenance: ``designation``, ``source`` and what
    the catalogue publishes beside it (``published``)."""
    text = str(source)
    entry: dict = {}
    origin = f"rotordrop's catalogue ({text})"
    if text.endswith(".toml") or Path(text).is_file():
        path = Path(text)
        entry = read_toml(path, "bearing file")
        origin = f"the file {path.name}"
        base = entry.pop("bearing", None)
        if base is not None:
            entry = {**_entry(str(base)), **entry}
            origin += f" over rotordrop's catalogue ({base})"
    else:
        entry = _entry(text)
    labels = {k: entry.pop(k) for k in _LABELS if k in entry}
    given = {k: parse_value(k, v) for k, v in entry.items()}
    given.update({k: parse_value(k, v) for k, v in (values or {}).items()})
    from .ballset import BallSet
    missing = [k for k in ("Z", "Dw", "dm") if k not in given]
    if missing:
        raise ParameterError(f"bearing {text!r} gives no {missing[0]}: a ball set needs Z, Dw "
                             "and dm (a shipped name, or them in the file)")
    ballset = BallSet(**given)
    return ballset, {"designation": labels.get("designation", text), "source": origin,
                     "published": labels.get("published", {})}


def _number(key: str, text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter {key}={text!r} is not allowed: a number") from None


def similar(name: str, bore: float) -> dict:
    """The ball-set keys of the shipped bearing ``name`` made geometrically similar at the bore
    ``bore`` (m): Z, fi and fo as they are, Dw and dm scaled by bore / d (a ball set for a bore
    that the catalogue does not ship; its clearance is the caller's)."""
    entry = _entry(name)
    scale = bore / entry["d"]
    return {"Z": entry["Z"], "Dw": entry["Dw"] * scale, "dm": entry["dm"] * scale,
            "fi": entry["fi"], "fo": entry["fo"]}


# the lengths of an entry, which a geometrically similar bearing scales
LENGTHS = ("d", "D", "B", "Dw", "dm", "Pd")
# the bearing that for_journal scales where the catalogue has none for the journal
SCALED_FROM = "6205"


def bearing_keys(ballset) -> dict:
    """A station's keys from a ball set with its bore and width: the ring's Rb, Rm, Mb, Jb
    (its dimensions), the load ratings bearing_C (ISO 281) and bearing_C0 (ISO 76),
    bearing_width, and the ball set's own keys."""
    ring = ballset.inner_ring()
    return {"Rb": ring["Rb"], "Rm": ring["Rm"], "Mb": ring["Mb"], "Jb": ring["Jb"],
            "bearing_C": ballset.dynamic_rating(), "bearing_C0": ballset.static_rating(),
            "bearing_width": ballset.B,
            **{k: int(ballset.Z) if k == "Z" else float(getattr(ballset, k)) for k in BALL_KEYS}}


def for_journal(rs: float, clearance: float) -> tuple[dict, str]:
    """The touch-down bearing for a journal of radius ``rs`` (m) and a wanted radial
    ``clearance`` (m), as a station's keys and a sentence saying which: the shipped bearing
    whose bore leaves the least clearance d / 2 - rs in (0, 2 clearance] (``bearing = NAME``);
    else the 6205 made geometrically similar at the bore 2 (rs + clearance), every length
    (bore, outside diameter, width, balls, pitch, internal clearance) scaled alike, as its
    numbers (:func:`bearing_keys`)."""
    table = _catalogue()
    fits = sorted((0.5 * entry["d"] - rs, name) for name, entry in table.items()
                  if 0.0 < 0.5 * entry["d"] - rs <= 2.0 * clearance)
    if fits:
        gap, name = fits[0]
        return {"bearing": name}, (f"{name} from rotordrop's catalogue (bore {table[name]['d']:g}"
                                   f" m: radial clearance {gap:.4g} m)")
    from .ballset import BallSet
    entry = {k: v for k, v in table[SCALED_FROM].items() if k not in _LABELS}
    scale = 2.0 * (rs + clearance) / entry["d"]
    scaled = BallSet(**{k: v * scale if k in LENGTHS else v for k, v in entry.items()})
    return bearing_keys(scaled), (
        f"no shipped bearing takes the journal: the {SCALED_FROM} made geometrically similar "
        f"at the bore {scaled.d:.4g} m (every length x {scale:.4g}: Dw {scaled.Dw:.4g} m, dm "
        f"{scaled.dm:.4g} m, Pd {scaled.Pd:.3g} m; its ring's mass and inertia from those "
        "dimensions, C and C0 by ISO 281 and ISO 76); give your bearing's own values")


def journal_misfit(ballset, rs: float) -> str | None:
    """Why a journal of radius ``rs`` (m) does not fit the bore (0 < rs < d / 2 it must be), or
    None where it does."""
    if not ballset.d > 0.0:
        return "the bearing gives no bore d"
    if not 0.0 < rs < 0.5 * ballset.d:
        return (f"the journal Rs={rs:g} m does not fit the bore: 0 < Rs < d/2 = "
                f"{0.5 * ballset.d:g} m")
    return None


UNITS = {"Z": "", "Dw": "m", "dm": "m", "alpha0": "rad", "fi": "1", "fo": "1", "Pd": "m",
         "d": "m", "D": "m", "B": "m", "E_contact": "Pa", "nu_contact": "1"}
MEANING = {"Z": "balls", "Dw": "ball diameter", "dm": "pitch diameter",
           "alpha0": "nominal contact angle", "fi": "inner groove radius / Dw",
           "fo": "outer groove radius / Dw", "Pd": "diametral clearance", "d": "bore",
           "D": "outside diameter", "B": "width", "E_contact": "Young's modulus",
           "nu_contact": "Poisson's ratio"}


def bearing_show(bearing: str, set: dict | None = None, load: float | None = None) -> dict:
    """What ``rotordrop bearing show`` reports of a ball set (SI units): its geometry (the
    ball-set keys), ``gamma``, the Hertz constants ``K_inner``, ``K_outer`` and ``K_ball``
    (N/m^1.5), ``C_N`` (ISO 281's formula) and ``C0_N`` (ISO 76's definition), the inner
    ring's ``Mb``, ``Jb``, ``Rb``, ``Rm`` where the bore and width are known, and at a radial
    ``load`` (N) with a ball on the load line ``deflection_m``, ``stiffness_N_per_m`` and
    ``max_ball_load_N``.

    Parameters
    ----------
    bearing : str
        A shipped name (:func:`names`) or a bearing file.
    set : dict, optional
        Ball-set keys over it (key: value or text), and ``Rs``, a journal radius (m) that the
        bore must fit.
    load : float, optional
        A radial load (N).
    """
    if load is not None and not (isinstance(load, (int, float)) and load > 0.0
                                 and math.isfinite(load)):
        raise ParameterError(f"--load {load!r} is not allowed: a radial load > 0 N")
    values = dict(set or {})
    journal = values.pop("Rs", None)
    ballset, provenance = load_bearing(bearing, values)
    if journal is not None:
        journal = _number("Rs", journal)
        reason = journal_misfit(ballset, journal)
        if reason:
            raise ParameterError(f"parameter Rs={journal!r} is not allowed: {reason}")
    out = {"bearing": str(bearing), **provenance, "geometry": ballset.__dict__.copy(),
           "gamma": ballset.gamma, "K_inner": ballset.K_inner, "K_outer": ballset.K_outer,
           "K_ball": ballset.K_ball, "C_N": ballset.dynamic_rating(),
           "C0_N": ballset.static_rating()}
    if ballset.d > 0.0 and ballset.B > 0.0:
        out["inner_ring"] = ballset.inner_ring()
    if journal is not None:
        out["Rs"] = journal
        out["clearance_m"] = 0.5 * ballset.d - out["Rs"]
    if load is not None:
        out["load_N"] = float(load)
        out.update(ballset.under_load(float(load)))
    return out


def describe(shown: dict) -> list[str]:
    """The lines ``rotordrop bearing show`` prints of :func:`bearing_show`'s answer."""
    lines = [f"{shown['designation']} ({shown['source']})"]
    for key, value in shown["geometry"].items():
        if isinstance(value, float) and math.isnan(value):
            continue
        extra = f" ({math.degrees(value):g} deg)" if key == "alpha0" else ""
        lines.append(f"  {key:<11} {value:>12.6g} {UNITS[key]:<4} {MEANING[key]}{extra}")
    lines.append(f"  gamma       {shown['gamma']:>12.6g}      Dw cos(alpha0) / dm")
    for key, meaning in (("K_inner", "inner contact, Q = K delta^1.5 (exact Hertz)"),
                         ("K_outer", "outer contact"), ("K_ball", "a ball, both contacts")):
        lines.append(f"  {key:<11} {shown[key]:>12.6g} N/m^1.5 {meaning}")
    lines.append(f"  C_N         {shown['C_N']:>12.6g} N    basic dynamic load rating "
                 "(ISO 281's formula)")
    lines.append(f"  C0_N        {shown['C0_N']:>12.6g} N    basic static load rating "
                 "(ISO 76's definition: 4200 MPa)")
    if "inner_ring" in shown:
        ring = shown["inner_ring"]
        lines.append(f"  inner ring  Mb {ring['Mb']:.4g} kg, Jb {ring['Jb']:.4g} kg m^2, "
                     f"Rb {ring['Rb']:.6g} m, Rm {ring['Rm']:.6g} m (an annulus from the bore "
                     "to the raceway)")
    if "Rs" in shown:
        lines.append(f"  journal     Rs {shown['Rs']:.6g} m: clearance_m "
                     f"{shown['clearance_m']:.6g} (d/2 - Rs)")
    if "load_N" in shown:
        lines.append(f"  at {shown['load_N']:g} N (a ball on the load line): deflection_m "
                     f"{shown['deflection_m']:.6g}, stiffness_N_per_m "
                     f"{shown['stiffness_N_per_m']:.6g}, max_ball_load_N "
                     f"{shown['max_ball_load_N']:.6g}")
    return lines
