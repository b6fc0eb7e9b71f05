"""A touch-down bearing's faces, the station kind of the axial direction: the axial contact
between the rotor and its inner ring's face, and its friction (docs/model.md, "The axial
direction and vertical rotors"); the thrust AMB is the AMB's (:mod:`rotordrop.stations.amb`).

The rotor is rigid axially (its centre's displacement Zc); each station with faces has its
inner ring's axial displacement Zb on a spring to the housing (rigid axially). A down face stops
the rotor moving toward -z: its penetration is (Zb - Zc) - c_axial and it pushes the rotor
toward +z (sigma = +1); an up face the reverse. With both (a duplex pair) at most one touches,
since c_axial > 0. The face is a uniform annulus of mean radius R_face: no lateral force and no
tilting moment (D21).

Its kernel leaves, which the engine calls once a step for all faces: :func:`face_forces` (the
forces and the friction's torques), :func:`face_rates` (the rings' axial accelerations and the
faces' quadratures), :func:`fold_faces` (their metrics), :func:`add_face_energy`; and
:func:`pair_equivalent_load`, the life of the angular-contact pair a face station stands for.
"""

import math

from numba import njit

from ..kernels.friction import friction_coefficient
from ..kernels.layout import (AX_MASS, FC_C, FC_CB, FC_CC, FC_DOWN, FC_IMB, FC_KB, FC_KC, FC_R,
                              FC_STATION, FC_UP, FQ_E_CONTACT, FQ_E_RING, FQ_E_SLIDING, FQ_INT_NA,
                              FQ_INT_SLIP, FS_DDOT, FS_DELTA, FS_FF, FS_NA, FS_SIGMA, FS_VF,
                              INDEX_MASK, M_AX_DELTA_PREV, M_AX_MAXN, M_AX_STEPS, M_AX_TFIRST,
                              M_AX_TMAXN, M_AX_T_PREV, M_AX_ZMAX, M_AX_ZMIN, NFC, NFQ, NFS, NRING,
                              Q_IJB, RG_PB, SE_CONTACT, SE_KIN_RING, SE_RING, SI_AXIAL, SI_AXQ,
                              SI_F_AXIAL, SI_F_FACES, SI_N, SI_NF, SI_NPOS, SI_NT, SI_RING,
                              SI_SPINS, SI_S_FACE, SI_S_TORQUE, STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def face_penetration(dz, dvz, down, up, c):
    """The penetration (m), its rate (m/s) and the face force's sign on the rotor of a station
    whose rotor stands ``dz`` = Zc - Zb (m) from its ring, moving at ``dvz`` (m/s): the down
    face's when the rotor is below the ring's middle (or only a down face stops it), else the
    up face's. ``down``, ``up``: 1.0 where that face exists."""
    if down != 0.0 and (up == 0.0 or dz < 0.0):
        return -dz - c, -dvz, 1.0
    if up != 0.0:
        return dz - c, dvz, -1.0
    return -c, 0.0, 0.0


@njit(**STRUCTURE_KERNEL, _nrt=False)
def face_force(delta, ddot, kc, cc):
    """The face's normal force N_a (N) at penetration ``delta`` (m) and its rate ``ddot``
    (m/s): Kc_axial delta + Cc_axial delta', clipped at 0 (D2's default), while delta > 0."""
    if not delta > 0.0:
        return 0.0
    return max(0.0, kc * delta + cc * ddot)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def face_friction(v_face, n_axial, q):
    """The face's friction force (N), signed as the face's slip ``v_face`` (m/s) = R_face
    (p_s' - psi_b'), by the station's friction law (its row ``q``; D3, D6)."""
    return friction_coefficient(v_face, q) * n_axial


@njit(**STRUCTURE_KERNEL, _nrt=False)
def face_energy(delta, kc):
    """The face contact's elastic energy (J) at penetration ``delta`` (m)."""
    return 0.5 * kc * delta * delta if delta > 0.0 else 0.0


# ISO 281's factors for a pair of 40-degree angular-contact ball bearings, back to back (the
# touch-down bearing of a rotor with faces, D22): P = Fr + 0.55 Fa up to Fa / Fr = e = 1.14,
# else 0.57 Fr + 0.93 Fa; ISO 76's static P0 = Fr + 0.52 Fa
PAIR_E, PAIR_Y1, PAIR_X2, PAIR_Y2, PAIR_Y0 = 1.14, 0.55, 0.57, 0.93, 0.52


@njit(**STRUCTURE_KERNEL, _nrt=False)
def pair_equivalent_load(radial, axial):
    """The equivalent dynamic load (N) of a pair of 40-degree angular-contact ball bearings
    under the radial load ``radial`` and the axial load ``axial`` (N; ISO 281)."""
    if axial <= PAIR_E * radial:
        return radial + PAIR_Y1 * axial
    return PAIR_X2 * radial + PAIR_Y2 * axial


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def face_state(y, qf, h, k):
    """Face station ``k``'s penetration (m), its rate (m/s), its sign on the rotor and its
    force N_a (N) at state ``y``."""
    npos = h[SI_NPOS]
    ax = h[SI_AXIAL]
    f = h[SI_F_FACES] + NFC * k
    delta, ddot, sigma = face_penetration(y[ax] - y[ax + 1 + k],
                                          y[npos + ax] - y[npos + ax + 1 + k],
                                          qf[f + FC_DOWN], qf[f + FC_UP], qf[f + FC_C])
    return delta, ddot, sigma, face_force(delta, ddot, qf[f + FC_KC], qf[f + FC_CC])


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def face_forces(y, qf, qi, h, qs, scr):
    """Each face station's face force, its friction and slip into the scratch (FS_*, one record
    a tdb station), and the friction's torque -F_f R_face on the station's spin."""
    npos = h[SI_NPOS]
    ow = npos + h[SI_N]
    ring = h[SI_RING]
    torque = h[SI_S_TORQUE]
    spins = h[SI_SPINS]
    face = h[SI_S_FACE]
    for s in range(h[SI_NT]):  # a station without faces has no face force (the ring's drag)
        scr[face + NFS * s + FS_NA] = 0.0
    for k in range(h[SI_NF]):
        f = h[SI_F_FACES] + NFC * k
        s = int(qf[f + FC_STATION])
        delta, ddot, sigma, n_axial = face_state(y, qf, h, k)
        spin = qi[spins + s] & INDEX_MASK
        radius = qf[f + FC_R]
        v_face = radius * (y[ow + spin] - y[npos + ring + NRING * s + RG_PB])
        f_face = face_friction(v_face, n_axial, qs[s])
        at = face + NFS * s
        scr[at + FS_NA] = n_axial
        scr[at + FS_SIGMA] = sigma
        scr[at + FS_FF] = f_face
        scr[at + FS_VF] = v_face
        scr[at + FS_DELTA] = delta
        scr[at + FS_DDOT] = ddot
        scr[torque + spin] -= f_face * radius


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def fold_faces(t, y, qf, h, mf, mg, counted, wt):
    """Fold each face station's sample at time ``t`` into its row of ``mf`` (NM layout): the
    largest face force and when, the first axial contact (interpolated linearly within the
    step from the previous sample's penetration), the steps in contact (when ``counted``,
    weighed by ``wt``); and the rotor's least and largest Zc into ``mg``."""
    for k in range(h[SI_NF]):
        m = mf[k]
        delta, _, _, n_axial = face_state(y, qf, h, k)
        if n_axial > m[M_AX_MAXN]:
            m[M_AX_MAXN] = n_axial
            m[M_AX_TMAXN] = t
        if delta > 0.0:
            if m[M_AX_TFIRST] < 0.0:
                before = m[M_AX_DELTA_PREV]
                if before < 0.0 and math.isfinite(before):
                    m[M_AX_TFIRST] = m[M_AX_T_PREV] + (t - m[M_AX_T_PREV]) * (
                        -before / (delta - before))
                else:
                    m[M_AX_TFIRST] = t
            if counted:
                m[M_AX_STEPS] += wt
        m[M_AX_DELTA_PREV] = delta
        m[M_AX_T_PREV] = t
    zc = y[h[SI_AXIAL]]
    if zc < mg[M_AX_ZMIN]:
        mg[M_AX_ZMIN] = zc
    if zc > mg[M_AX_ZMAX]:
        mg[M_AX_ZMAX] = zc


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def face_rates(y, qf, h, qs, dy, scr):
    """Each face station's ring's axial acceleration (Zb''), the face friction's torque on its
    ring, and its axial quadratures (FQ_*) into ``dy``, from the faces' scratch
    (:func:`face_forces`). Returns the faces' total force on the rotor along +z (N)."""
    npos = h[SI_NPOS]
    ax = h[SI_AXIAL]
    ring = h[SI_RING]
    face = h[SI_S_FACE]
    axq = h[SI_AXQ]
    nf = h[SI_NF]
    total = 0.0
    for k in range(nf):
        f = h[SI_F_FACES] + NFC * k
        s = int(qf[f + FC_STATION])
        at = face + NFS * s
        n_axial = scr[at + FS_NA]
        sigma = scr[at + FS_SIGMA]
        f_face = scr[at + FS_FF]
        delta = scr[at + FS_DELTA]
        zb = y[ax + 1 + k]
        vzb = y[npos + ax + 1 + k]
        dy[npos + ring + NRING * s + RG_PB] += f_face * qf[f + FC_R] * qs[s, Q_IJB]
        dy[npos + ax + 1 + k] = (-qf[f + FC_KB] * zb - qf[f + FC_CB] * vzb
                                 - sigma * n_axial) * qf[f + FC_IMB]
        total += sigma * n_axial
        e = axq + NFQ * k
        dy[e + FQ_E_CONTACT] = ((n_axial - qf[f + FC_KC] * delta) * scr[at + FS_DDOT]
                                if delta > 0.0
                                else 0.0)
        dy[e + FQ_E_SLIDING] = f_face * scr[at + FS_VF]
        dy[e + FQ_E_RING] = qf[f + FC_CB] * vzb * vzb
        dy[e + FQ_INT_NA] = n_axial
        dy[e + FQ_INT_SLIP] = n_axial * abs(scr[at + FS_VF])
    return total


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def face_base_inertia(y, qf, h, dy, az):
    """The inertial force of the base's axial acceleration ``az`` (m/s^2) on the rotor's Zc and
    on each face station's ring Zb, relative to the base: -az on their accelerations. Returns
    its power (W), -az (M Zc' + sum Mb Zb')."""
    npos = h[SI_NPOS]
    ax = h[SI_AXIAL]
    dy[npos + ax] -= az
    power = -qf[h[SI_F_AXIAL] + AX_MASS] * az * y[npos + ax]
    for k in range(h[SI_NF]):
        dy[npos + ax + 1 + k] -= az
        power -= az * y[npos + ax + 1 + k] / qf[h[SI_F_FACES] + NFC * k + FC_IMB]
    return power


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def add_face_energy(y, qf, h, out):
    """Add each face station's energy (J) into ``out`` (SE_* layout): its ring's axial motion,
    its ring's axial spring and its face contact."""
    ax = h[SI_AXIAL]
    ov = h[SI_NPOS]
    for k in range(h[SI_NF]):
        f = h[SI_F_FACES] + NFC * k
        delta, _, _, _ = face_state(y, qf, h, k)
        out[SE_KIN_RING] += 0.5 * y[ov + ax + 1 + k] ** 2 / qf[f + FC_IMB]
        out[SE_RING] += 0.5 * qf[f + FC_KB] * y[ax + 1 + k] ** 2
        out[SE_CONTACT] += face_energy(delta, qf[f + FC_KC])
