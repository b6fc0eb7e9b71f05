"""Straight-line code for the paper rotor's sparsity pattern (writes ``kernels/pattern.py``).

The engine's linear part (the stations' points, the lateral rows, the spins' solve, the damping
powers, the unbalance's work) runs dense loops over every coefficient of a prepared rotor. For
the paper's rotor, whose pattern is known ahead (where each block of ``qf`` lies, which of its
coefficients are not zero), this module writes the same sums over the non-zero coefficients
only, each in column order, so that every sum is the dense loop's to the bit. The coefficients
are read from ``qf`` at constant offsets: the parameters still arrive at run time, only the
pattern is compiled in.

:func:`rotordrop.rotors.sparsity.pattern_key` names a prepared rotor's pattern;
:func:`rotordrop.rotors.structure.prepare` sets ``qi[SI_PATTERN]`` to ``PATTERN_PAPER`` where
the key is the one the module was written for, and the engine then takes the straight-line code
(any other rotor, and the paper's rotor with a coefficient the pattern holds as zero, takes the
dense loops).

A development script, outside the package (which never imports it): write the module again
after an edit of the layout or of :func:`pattern_source`::

    python verification/write_pattern.py

(``tests/test_pattern.py`` checks that the module in the package is what this writes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotordrop import kernels as K
from rotordrop.rotors.sparsity import pattern_key

MODULE = Path(K.__file__).resolve().parent / "pattern.py"


class _Writer:
    """The lines of one generated function; sums as a running total, the dense loop's order."""

    def __init__(self, qf):
        self.qf = qf
        self.lines = []

    def sum(self, target, terms, start="0.0"):
        """``target`` = start + sum of qf[c] * v over the terms (c, v) whose qf[c] != 0."""
        self.lines.append(f"    {target} = {start}")
        for c, v in terms:
            if self.qf[c] != 0.0:
                self.lines.append(f"    {target} += qf[{c}] * {v}")

    def function(self, signature, doc):
        body = self.lines or ["    pass"]
        self.lines = []
        return ["", "", '@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")',
                f"def {signature}:", f'    """{doc}"""', *body]


def _header_literal(qi: np.ndarray) -> str:
    """The header of a rotor that takes the straight-line code (``SI_PATTERN`` set), as the
    text of a tuple of ints, one indented line a row of 16."""
    head = [int(v) & K.INDEX_MASK for v in qi[:K.SI_HEAD]]
    head[K.SI_PATTERN] = K.PATTERN_PAPER
    rows = [", ".join(str(v) for v in head[i:i + 16]) for i in range(0, len(head), 16)]
    return "(\n" + ",\n".join(f"    {row}" for row in rows) + ",\n)"


def pattern_source(qf: np.ndarray, qi: np.ndarray) -> str:
    """The module's text for the pattern of the prepared rotor ``qf``, ``qi``."""
    h = [int(v) for v in qi[:K.SI_HEAD]]
    n, m, nz = h[K.SI_N], h[K.SI_M], h[K.SI_NZ]
    nt, na, nu = h[K.SI_NT], h[K.SI_NA], h[K.SI_NU]
    npos = h[K.SI_NPOS]
    ov, ow = npos, npos + n
    forces, torque, pdd = h[K.SI_S_FORCES], h[K.SI_S_TORQUE], h[K.SI_S_PDD]
    pts = h[K.SI_F_PTS]
    w = _Writer(qf)
    out = ['"""Straight-line code for one rotor pattern (the paper\'s): written by',
           "verification/write_pattern.py, do not edit.",
           '"""', "", "from numba import njit", "", "from .layout import STRUCTURE_KERNEL", "",
           "# rotordrop.rotors.sparsity.pattern_key of the rotor written for",
           f'PATTERN_KEY = "{pattern_key(qf, qi)}"', "",
           "# its layout header, as rotordrop.kernels.structure.header reads it from qi (the key",
           "# covers the header: a rotor with this key has this header); the integrators' pattern",
           "# entries take it as a constant, so that every offset and size is known to the compiler",
           f"PATTERN_HEADER = {_header_literal(qi)}"]

    def point(p, row, offset):
        at = pts + 2 * n * p + row * n
        return [(at + j, f"y[{offset + j}]") for j in range(n)]

    for p in range(nt + na):
        for k, (offset, xs) in enumerate(((0, (K.PT_X, K.PT_Y)), (ov, (K.PT_VX, K.PT_VY)))):
            for row in range(2):
                w.sum("v", point(p, row, offset))
                w.lines.append(f"    scr[{p * K.NPT + xs[row]}] = v")
    out += w.function("pattern_points(y, qf, scr)",
                      "The tdb and AMB stations' points and velocities into the scratch.")
    # the spins: the torsion springs' and the spin dampers' torques, term by term, then
    # p'' = J^-1 tau, the dense loop's order
    for where, count, offset in ((K.SI_F_TRS, K.SI_NTRS, n), (K.SI_F_SDM, K.SI_NSDM, ow)):
        at = h[where]
        for k in range(h[count]):
            w.sum("v", [(at + 1 + j, f"y[{offset + j}]") for j in range(m)])
            for j in range(m):
                if qf[at + 1 + j] != 0.0:
                    w.lines.append(f"    scr[{torque + j}] -= qf[{at}] * qf[{at + 1 + j}] * v")
            at += m + 1
    jinv = h[K.SI_F_JINV]
    for i in range(m):
        w.sum("acc", [(jinv + m * i + j, f"scr[{torque + j}]") for j in range(m)])
        w.lines += [f"    scr[{pdd + i}] = acc", f"    dy[{ow + i}] = acc"]
    out += w.function("pattern_spins(y, qf, scr, dy)",
                      "The spins' accelerations into the scratch and ``dy``.")
    # the lateral rows on z = [q, q', f, ...]: q and q' read from y, the rest from the scratch
    lat, agrav = h[K.SI_F_LAT], h[K.SI_F_AGRAV]

    def z(j):
        return f"y[{j}]" if j < n else f"y[{ov + j - n}]" if j < 2 * n else \
            f"scr[{forces + j - 2 * n}]"

    for i in range(n):
        w.sum("acc", [(lat + nz * i + j, z(j)) for j in range(nz)])
        w.lines.append(f"    dy[{ov + i}] = qf[{agrav + i}] + acc")
    out += w.function("pattern_lateral(y, qf, scr, dy)",
                      "The lateral accelerations into ``dy``.")
    # kinematics
    for i in range(npos):
        w.lines.append(f"    dy[{i}] = y[{ov + i}]")
    out += w.function("pattern_kinematics(y, dy)", "The positions' rates.")
    # the damping elements' powers, each the sum of its rank-one terms c (b . v)^2 in order
    quad, ne, nes = h[K.SI_QUAD], h[K.SI_NE], h[K.SI_NES]
    powers = {}
    for where, count, elements, size, offset, first in (
            (K.SI_F_DMP, K.SI_NDMP, K.SI_DMP_ELEM, n, ov, quad),
            (K.SI_F_SDM, K.SI_NSDM, K.SI_SDM_ELEM, m, ow, quad + ne)):
        at = h[where]
        for k in range(h[count]):
            w.sum("v", [(at + 1 + j, f"y[{offset + j}]") for j in range(size)])
            e = first + int(qi[h[elements] + k])
            w.lines.append(f"    p{e} = {'p%d' % e if e in powers else '0.0'} + qf[{at}] * v * v")
            powers[e] = True
            at += size + 1
    for e in range(quad, quad + ne + nes):
        w.lines.append(f"    dy[{e}] = {'p%d' % e if e in powers else '0.0'}")
    out += w.function("pattern_damping(y, qf, dy)", "Each damping element's power into ``dy``.")
    # the unbalances' work: sum_u f_u . v_u
    w.lines.append("    total = 0.0")
    for u in range(nu):
        p = nt + na + u
        f = forces + 2 * p
        w.sum("vx", point(p, 0, ov))
        w.sum("vy", point(p, 1, ov))
        w.lines.append(f"    total += scr[{f}] * vx + scr[{f + 1}] * vy")
    w.lines.append("    return total")
    out += w.function("pattern_unbalance_work(y, qf, scr)", "The unbalance forces' power.")
    return "\n".join(out) + "\n"


def paper_pattern() -> tuple[np.ndarray, np.ndarray]:
    """The paper's rotor prepared (Table 1, velocity control): the pattern written."""
    from rotordrop.params import Params
    from rotordrop.rotors.structure import paper_structure, prepare

    qf, qi, _ = prepare(paper_structure(Params()), "velocity", 40.0)
    return qf, qi


def write() -> Path:
    """Write :data:`MODULE` for the paper's pattern; return its path."""
    MODULE.write_text(pattern_source(*paper_pattern()))
    return MODULE


if __name__ == "__main__":
    print(write())
