"""Straight-line code for one rotor pattern (the paper's): written by
verification/write_pattern.py, do not edit.
"""

from numba import njit

from .layout import STRUCTURE_KERNEL

# rotordrop.rotors.sparsity.pattern_key of the rotor written for
PATTERN_KEY = "7e81fe418a19f62902e3e05126373f10b05033a6f430facc8f9611e202784467"

# its layout header, as rotordrop.kernels.structure.header reads it from qi (the key
# covers the header: a rotor with this key has this header); the integrators' pattern
# entries take it as a constant, so that every offset and size is known to the compiler
PATTERN_HEADER = (
    4, 2, 1, 1, 1, 0, 0, 0, 2, 2, 11, 6, 22, 24, 24, 43,
    0, 38, 69, 0, 4, 11, 14, 25, 41, 57, 61, 8, 1, 14, 65, 121,
    179, 153, 4, 63, 173, 2, 67, 16, 24, 30, 32, 34, 0, 1, 195, 196,
    0, 195, 0, 0, 0, 0, 0, 0, 1, 20, 35, 0, 0, 0, 0,
)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_points(y, qf, scr):
    """The tdb and AMB stations' points and velocities into the scratch."""
    v = 0.0
    v += qf[123] * y[2]
    scr[0] = v
    v = 0.0
    v += qf[128] * y[3]
    scr[1] = v
    v = 0.0
    v += qf[123] * y[13]
    scr[2] = v
    v = 0.0
    v += qf[128] * y[14]
    scr[3] = v
    v = 0.0
    v += qf[131] * y[2]
    scr[4] = v
    v = 0.0
    v += qf[136] * y[3]
    scr[5] = v
    v = 0.0
    v += qf[131] * y[13]
    scr[6] = v
    v = 0.0
    v += qf[136] * y[14]
    scr[7] = v


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_spins(y, qf, scr, dy):
    """The spins' accelerations into the scratch and ``dy``."""
    v = 0.0
    v += qf[9] * y[4]
    v += qf[10] * y[5]
    scr[30] -= qf[8] * qf[9] * v
    scr[31] -= qf[8] * qf[10] * v
    v = 0.0
    v += qf[174] * y[15]
    v += qf[175] * y[16]
    scr[30] -= qf[173] * qf[174] * v
    scr[31] -= qf[173] * qf[175] * v
    v = 0.0
    v += qf[177] * y[15]
    scr[30] -= qf[176] * qf[177] * v
    acc = 0.0
    acc += qf[4] * scr[30]
    scr[32] = acc
    dy[15] = acc
    acc = 0.0
    acc += qf[7] * scr[31]
    scr[33] = acc
    dy[16] = acc


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_lateral(y, qf, scr, dy):
    """The lateral accelerations into ``dy``."""
    acc = 0.0
    acc += qf[65] * y[0]
    acc += qf[67] * y[2]
    acc += qf[69] * y[11]
    acc += qf[71] * y[13]
    acc += qf[77] * scr[28]
    dy[11] = qf[0] + acc
    acc = 0.0
    acc += qf[80] * y[1]
    acc += qf[82] * y[3]
    acc += qf[84] * y[12]
    acc += qf[86] * y[14]
    acc += qf[92] * scr[29]
    dy[12] = qf[1] + acc
    acc = 0.0
    acc += qf[93] * y[0]
    acc += qf[95] * y[2]
    acc += qf[97] * y[11]
    acc += qf[99] * y[13]
    acc += qf[101] * scr[24]
    acc += qf[103] * scr[26]
    dy[13] = qf[2] + acc
    acc = 0.0
    acc += qf[108] * y[1]
    acc += qf[110] * y[3]
    acc += qf[112] * y[12]
    acc += qf[114] * y[14]
    acc += qf[116] * scr[25]
    acc += qf[118] * scr[27]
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
    v += qf[155] * y[12]
    v += qf[157] * y[14]
    p24 = 0.0 + qf[153] * v * v
    v = 0.0
    v += qf[159] * y[11]
    v += qf[161] * y[13]
    p24 = p24 + qf[158] * v * v
    v = 0.0
    v += qf[164] * y[11]
    p25 = 0.0 + qf[163] * v * v
    v = 0.0
    v += qf[170] * y[12]
    p25 = p25 + qf[168] * v * v
    v = 0.0
    v += qf[174] * y[15]
    v += qf[175] * y[16]
    p26 = 0.0 + qf[173] * v * v
    v = 0.0
    v += qf[177] * y[15]
    p27 = 0.0 + qf[176] * v * v
    dy[24] = p24
    dy[25] = p25
    dy[26] = p26
    dy[27] = p27


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def pattern_unbalance_work(y, qf, scr):
    """The unbalance forces' power."""
    total = 0.0
    vx = 0.0
    vx += qf[137] * y[11]
    vy = 0.0
    vy += qf[142] * y[12]
    total += scr[28] * vx + scr[29] * vy
    return total
