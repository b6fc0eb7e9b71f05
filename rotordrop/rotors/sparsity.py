"""A prepared rotor's sparsity pattern, named: :func:`pattern_key` is what
:func:`rotordrop.rotors.structure.prepare` compares with the key that ``kernels/pattern.py`` was
written for (``verification/write_pattern.py`` writes it), to set ``qi[SI_PATTERN]`` where the
rotor can take the straight-line code."""

from __future__ import annotations

import hashlib

import numpy as np

from .. import kernels as K


def regions(qi: np.ndarray) -> list[tuple[int, int]]:
    """(start, size) in ``qf`` of every block the straight-line code reads."""
    h = qi[:K.SI_HEAD]
    n, m, nz = int(h[K.SI_N]), int(h[K.SI_M]), int(h[K.SI_NZ])
    points = int(h[K.SI_NT] + h[K.SI_NA] + h[K.SI_NU])
    return [(int(h[K.SI_F_PTS]), 2 * n * points), (int(h[K.SI_F_LAT]), n * nz),
            (int(h[K.SI_F_DMP]), int(h[K.SI_NDMP]) * (n + 1)),
            (int(h[K.SI_F_SDM]), int(h[K.SI_NSDM]) * (m + 1)),
            (int(h[K.SI_F_TRS]), int(h[K.SI_NTRS]) * (m + 1)), (int(h[K.SI_F_JINV]), m * m)]


def pattern_key(qf: np.ndarray, qi: np.ndarray) -> str:
    """The hex SHA-256 of a prepared rotor's pattern: its layout header (``SI_PATTERN`` left
    out), the damping terms' elements, and which coefficients of the blocks the straight-line
    code reads are not zero."""
    head = np.array(qi[:K.SI_HEAD], dtype=np.int64)
    head[K.SI_PATTERN] = 0
    digest = hashlib.sha256(head.tobytes())
    for at, count in ((K.SI_DMP_ELEM, K.SI_NDMP), (K.SI_SDM_ELEM, K.SI_NSDM)):
        digest.update(np.asarray(qi[qi[at]:qi[at] + qi[count]], dtype=np.int64).tobytes())
    for start, size in regions(qi):
        digest.update(np.asarray(qf[start:start + size] != 0.0).tobytes())
    return digest.hexdigest()
