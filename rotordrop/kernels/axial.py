"""A touch-down bearing's faces: the axial contact between the rotor and its inner ring's face,
its friction, and the thrust AMB (docs/model.md, "The axial direction and vertical rotors").

The rotor is rigid axially (its centre's displacement Zc); each station with faces has its
inner ring's axial displacement Zb on a spring to the housing (rigid axially). A down face stops
the rotor moving toward -z: its penetration is (Zb - Zc) - c_axial and it pushes the rotor
toward +z (sigma = +1); an up face the reverse. With both (a duplex pair) at most one touches,
since c_axial > 0. The face is a uniform annulus of mean radius R_face: no lateral force and no
tilting moment (D21).
"""

from numba import njit

from .contact import friction_coefficient
from .layout import CONTROL_PD, STRUCTURE_KERNEL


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


@njit(**STRUCTURE_KERNEL, _nrt=False)
def thrust_force(law, zc, vzc, weight_z, load, pz, dz, capacity):
    """The thrust AMB's force (N, along +z) on the rotor at Zc (m) moving at Zc' (m/s): while
    pd is in force, clip(M g_z - axial_load - P_z Zc - D_z Zc', -capacity, capacity); it fails
    with the radial AMBs and comes back only where the run re-levitates (pd)."""
    if law != CONTROL_PD:
        return 0.0
    f = weight_z - load - pz * zc - dz * vzc
    return min(capacity, max(-capacity, f))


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
