"""The touch-down bearing as a bushing (``bearing_model = "bushing"``; docs/model.md, "The
touch-down bearing as a bushing"): a sleeve that does not turn, on the compliant mount the ring
has (Mb, Kb, Cb to the housing), its bore worn by Archard's law in place of a fatigue life.

What is the bushing's own lives here: the ring's keys that have no meaning on it (refused where
given), the ring drag it lacks (its kernel row holds the ring still: no inertia, no drag), its
wear from the contact's integral of N |u| dt, and its JSON keys. The engine integrates it as the
lumped ring held still: psi_b stays at rest, so the slip is the journal's alone and the whole
friction power F_mu |u| enters the contact.
"""

from __future__ import annotations

import math

from ..errors import ParameterError
from .ring import RING_KEYS  # the ring's keys, which a bushing has no use for

NAME = "bushing"
# the bushing's own keys (unit, meaning; defaults chosen here, not from a source)
WEAR_KEYS = ("k_wear", "H_bushing", "L_bushing", "wear_limit")
# its JSON keys, per station (null on a ring or a ball set)
OUTPUT_KEYS = ("wear_volume_m3", "wear_depth_m", "wear_fraction", "drops_to_wear_limit",
               "face_wear_volume_m3")
# the ring's JSON keys that have no meaning on a bushing (null there)
LIFE_KEYS = ("l10_fraction", "drops_to_l10", "static_safety")


def is_bushing(p) -> bool:
    """Whether the station of parameters ``p`` is a bushing."""
    return p.bearing_model == NAME


def refuse_ring_keys(given, where: str = "") -> None:
    """One line naming the first ring key among ``given`` (the keys a station or a run sets
    explicitly) where they set ``bearing_model = "bushing"``."""
    given = dict(given)
    if given.get("bearing_model") != NAME:
        return
    for key in RING_KEYS:
        if key in given:
            raise ParameterError(f"{where}{key}={given[key]!r} is not allowed with "
                                 "bearing_model='bushing': a bushing does not turn, so it has "
                                 f"no {', '.join(RING_KEYS)}")


def kernel_row(p) -> dict:
    """What a bushing changes in its station's kernel row (layout ``Q_*``, as names): the ring
    held still (Jb infinite, 1 / Jb = 0, so psi_b keeps its rest), and no ring drag (mu_psi,
    N0, Cb_psi 0). Empty for any other kind."""
    if not is_bushing(p):
        return {}
    return {"Q_JB": math.inf, "Q_IJB": 0.0, "Q_MUPSI": 0.0, "Q_N0": 0.0, "Q_CBPSI": 0.0}


def ring_inverse_inertia(p) -> float:
    """1 / Jb of the station's ring (1/(kg m^2)), 0 on a bushing (it does not turn)."""
    return 0.0 if is_bushing(p) else 1.0 / p.Jb


def preload(p) -> tuple[float, float]:
    """The preload's base and its stiffness (N, N/m) of :func:`rotordrop.thermal.
    grown_geometry`: a bushing has none, and so no preload growth."""
    return (0.0, 0.0) if is_bushing(p) else (p.N0, p.Kb)


def outputs(p, slip_work: float, face_slip_work: float | None) -> dict:
    """What a station of parameters ``p`` reports of its kind into its JSON: on a bushing its
    :func:`wear` and null :data:`LIFE_KEYS` (a bushing has no fatigue life); on a ring or a
    ball set null :data:`OUTPUT_KEYS`."""
    out = wear(p, slip_work, face_slip_work)
    if is_bushing(p):
        out.update({key: None for key in LIFE_KEYS})
    return out


def wear(p, slip_work: float, face_slip_work: float | None) -> dict:
    """The bushing's wear from the contact's integral of N |u| dt (``slip_work``, N m) and
    the face's of N_a |v_f| dt (N m; None without a face), by Archard's law V = k / H * that
    integral: ``wear_volume_m3``, ``wear_depth_m`` = V / (2 pi Rb L_bushing) (the bore's mean
    depth: a lower bound, real wear is local), ``wear_fraction`` of ``wear_limit`` and
    ``drops_to_wear_limit`` (null where nothing slid), ``face_wear_volume_m3``; all null on
    another kind."""
    if not is_bushing(p):
        return {key: None for key in OUTPUT_KEYS}
    volume = p.k_wear / p.H_bushing * slip_work
    depth = volume / (2.0 * math.pi * p.Rb * p.L_bushing)
    fraction = depth / p.wear_limit
    return {"wear_volume_m3": volume, "wear_depth_m": depth, "wear_fraction": fraction,
            "drops_to_wear_limit": 1.0 / fraction if fraction > 0 else None,
            "face_wear_volume_m3": (None if face_slip_work is None
                                    else p.k_wear / p.H_bushing * face_slip_work)}
