"""Straight-line code for one rotor pattern (the paper's): written by
rotordrop.rotors.straight_line, do not edit.
"""

from numba import njit

from .layout import STRUCTURE_KERNEL

# rotordrop.rotors.straight_line.pattern_key of the rotor written for
PATTERN_KEY = "2b819ab6fc841ef16c8c4cdddfb55ddc96c0a9c81846f12f947419e4a12dd50c"

# its layout header, as rotordrop.kernels.structure.header reads it from qi (the key
# covers the header: a rotor with this key has this header); the integrators' pattern
# entries take it as a constant, so that every offset and size is known to the compiler
PATTERN_HEADER = (
    4, 2, 1, 1, 1, 0, 0, 0, 2, 2, 11, 6, 22, 24, 24, 41,
    0, 35, 64, 0, 4, 8, 12, 16, 19, 33, 49, 65, 69, 73, 14, 77,
    133, 191, 165, 4, 58, 185, 2, 62, 16, 24, 30, 32, 34, 0, 1, 207,
    208, 0, 207, 0, 0, 0, 0, 0, 0, 1,
)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_points(y, qf, scr):
    """The tdb and AMB stations' points and velocities into the scratch."""
    v = 0.0
    v += qf[135] * y[2]
    scr[0] = v
    v = 0.0
    v += qf[140] * y[3]
    scr[1] = v
    v = 0.0
    v += qf[135] * y[13]
    scr[2] = v
    v = 0.0
    v += qf[140] * y[14]
    scr[3] = v
    v = 0.0
    v += qf[143] * y[2]
    scr[4] = v
    v = 0.0
    v += qf[148] * y[3]
    scr[5] = v
    v = 0.0
    v += qf[143] * y[13]
    scr[6] = v
    v = 0.0
    v += qf[148] * y[14]
    scr[7] = v


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_spins(y, qf, scr, dy):
    """The spins' accelerations into the scratch and ``dy``."""
    acc = 0.0
    acc += (qf[4] * scr[30] - qf[12] * y[15] - qf[8] * y[4])
    acc += (qf[5] * scr[31] - qf[13] * y[16] - qf[9] * y[5])
    scr[32] = acc
    dy[15] = acc
    acc = 0.0
    acc += (qf[6] * scr[30] - qf[14] * y[15] - qf[10] * y[4])
    acc += (qf[7] * scr[31] - qf[15] * y[16] - qf[11] * y[5])
    scr[33] = acc
    dy[16] = acc


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_lateral(y, qf, scr, dy):
    """The lateral accelerations into ``dy``."""
    acc = 0.0
    acc += qf[77] * y[0]
    acc += qf[79] * y[2]
    acc += qf[81] * y[11]
    acc += qf[83] * y[13]
    acc += qf[89] * scr[28]
    dy[11] = qf[0] + acc
    acc = 0.0
    acc += qf[92] * y[1]
    acc += qf[94] * y[3]
    acc += qf[96] * y[12]
    acc += qf[98] * y[14]
    acc += qf[104] * scr[29]
    dy[12] = qf[1] + acc
    acc = 0.0
    acc += qf[105] * y[0]
    acc += qf[107] * y[2]
    acc += qf[109] * y[11]
    acc += qf[111] * y[13]
    acc += qf[113] * scr[24]
    acc += qf[115] * scr[26]
    dy[13] = qf[2] + acc
    acc = 0.0
    acc += qf[120] * y[1]
    acc += qf[122] * y[3]
    acc += qf[124] * y[12]
    acc += qf[126] * y[14]
    acc += qf[128] * scr[25]
    acc += qf[130] * scr[27]
    dy[14] = qf[3] + acc


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_kinematics(y, dy):
    """The positions' rates."""
    dy[0] = y[11]
    dy[1] = y[12]
    dy[2] = y[13]
    dy[3] = y[14]
    dy[4] = y[15]
    dy[5] = y[16]
    dy[6] = y[17]
    dy[7] = y[18]
    dy[8] = y[19]
    dy[9] = y[20]
    dy[10] = y[21]


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_damping(y, qf, dy):
    """Each damping element's power into ``dy``."""
    v = 0.0
    v += qf[167] * y[12]
    v += qf[169] * y[14]
    p24 = 0.0 + qf[165] * v * v
    v = 0.0
    v += qf[171] * y[11]
    v += qf[173] * y[13]
    p24 = p24 + qf[170] * v * v
    v = 0.0
    v += qf[176] * y[11]
    p25 = 0.0 + qf[175] * v * v
    v = 0.0
    v += qf[182] * y[12]
    p25 = p25 + qf[180] * v * v
    v = 0.0
    v += qf[186] * y[15]
    v += qf[187] * y[16]
    p26 = 0.0 + qf[185] * v * v
    v = 0.0
    v += qf[189] * y[15]
    p27 = 0.0 + qf[188] * v * v
    dy[24] = p24
    dy[25] = p25
    dy[26] = p26
    dy[27] = p27


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_unbalance_work(y, qf, scr):
    """The unbalance forces' power."""
    total = 0.0
    vx = 0.0
    vx += qf[149] * y[11]
    vy = 0.0
    vy += qf[154] * y[12]
    total += scr[28] * vx + scr[29] * vy
    return total
