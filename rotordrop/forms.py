"""Response forms: classify each stretch of a drop as one of the model's forms (paper Fig. 5).

The kernel accumulates, over fixed windows of ``window_s`` seconds and at every step, the
fraction of time in contact, the number of contact onsets, the net angle that the contact point
travelled while in contact and the radial force. Each window is then given one form:

``free_flight``
    no contact at all in the window;
``backward_whirl`` / ``forward_whirl``
    in contact most of the window (``whirl_contact_fraction``) while the contact point travels
    at least ``whirl_angle_rad`` against (backward) or with (forward) the spin;
``jump``
    bouncing: contact part of the window only (less than ``rest_contact_fraction``), and the
    journal flies clear of the ring by more than ``jump_gap_fraction`` of the clearance;
``oscillation``
    oscillation at the bottom: in contact, or chattering within a small gap of the ring,
    without whirling.

Consecutive windows of one form become one stretch. A whirl is *sustained* when one of its
stretches lasts at least ``sustained_s``. The run's ``response_form`` is, as in the paper's
Figs. 6-8, backward (or forward) whirl when one is sustained, and otherwise whichever of jump
(bouncing) and oscillation at the bottom fills more of the run: every drop bounces first, and
one that soon settles is an oscillation. ``dominant_form`` is the form that fills the most time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels as K

FORMS = ("free_flight", "oscillation", "jump", "forward_whirl", "backward_whirl")


@dataclass(frozen=True)
class FormCriteria:
    """Thresholds of the response-form classification (see the module docstring)."""

    window_s: float = 0.01
    whirl_contact_fraction: float = 0.5
    whirl_angle_rad: float = np.pi / 2
    rest_contact_fraction: float = 0.95
    jump_gap_fraction: float = 0.05
    sustained_s: float = 0.1


def classify_windows(windows: np.ndarray, criteria: FormCriteria, clearance: float) -> list[str]:
    """The form of each window; ``windows`` has shape (n_windows, NWIN) from the kernel and
    ``clearance`` is the radial clearance (m)."""
    labels = []
    for row in windows:
        steps = row[K.WIN_STEPS]
        if steps <= 0:
            break
        fraction = row[K.WIN_CONTACT_STEPS] / steps
        angle = row[K.WIN_ANGLE]
        if row[K.WIN_CONTACT_STEPS] == 0:
            labels.append("free_flight")
        elif fraction >= criteria.whirl_contact_fraction and angle <= -criteria.whirl_angle_rad:
            labels.append("backward_whirl")
        elif fraction >= criteria.whirl_contact_fraction and angle >= criteria.whirl_angle_rad:
            labels.append("forward_whirl")
        elif (fraction < criteria.rest_contact_fraction
              and -row[K.WIN_MINDELTA] > criteria.jump_gap_fraction * clearance):
            labels.append("jump")
        else:
            labels.append("oscillation")
    return labels


def stretches(labels: list[str], window_s: float, t_end: float) -> list[dict]:
    """Merge consecutive equal labels into ``{start_s, end_s, form}`` stretches."""
    out: list[dict] = []
    for i, form in enumerate(labels):
        start = i * window_s
        end = min((i + 1) * window_s, t_end)
        if out and out[-1]["form"] == form:
            out[-1]["end_s"] = end
        else:
            out.append({"start_s": start, "end_s": end, "form": form})
    return out


def summarise(forms: list[dict], criteria: FormCriteria) -> dict:
    """Headline figures of a form timeline: response_form, dominant_form, time in each form,
    longest stretch of each form, and when the bouncing stops (end of the last jump)."""
    total = {form: 0.0 for form in FORMS}
    longest = {form: 0.0 for form in FORMS}
    for s in forms:
        length = s["end_s"] - s["start_s"]
        total[s["form"]] += length
        longest[s["form"]] = max(longest[s["form"]], length)
    if longest["backward_whirl"] >= criteria.sustained_s:
        response = "backward_whirl"
    elif longest["forward_whirl"] >= criteria.sustained_s:
        response = "forward_whirl"
    elif not forms:
        response = "free_flight"
    else:
        response = max(("jump", "oscillation", "free_flight"), key=total.get)
    dominant = max(total, key=total.get) if forms else "free_flight"
    jumps = [s["end_s"] for s in forms if s["form"] in ("jump", "free_flight")]
    return {
        "response_form": response,
        "dominant_form": dominant,
        "form_time_s": total,
        "longest_stretch_s": longest,
        "backward_whirl_s": total["backward_whirl"],
        "sustained_backward_whirl": longest["backward_whirl"] >= criteria.sustained_s,
        "bouncing_stops_s": max(jumps) if jumps else 0.0,
    }

def whirl_rate(x, y, vx, vy) -> np.ndarray:
    """Angular whirl rate (rad/s) of the journal about the bearing centre, 0 at the centre."""
    rho2 = x * x + y * y
    return np.divide(x * vy - y * vx, rho2, out=np.zeros_like(x), where=rho2 > 0)
