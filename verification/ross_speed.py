"""Speed, measured in one run: a 1 s drop of a flexible rotor converted from ROSS against ROSS's
own time response of the same rotor with its Rubbing fault at one node (needs the extra
rotordrop[ross]; part of nothing automatic: ``python verification/ross_speed.py [--out F]``).

The rotor is ROSS's ``rotor_example_with_damping()`` (33 shaft elements, 34 nodes, 204
coordinates), as in ROSS's own run_rubbing example: ROSS with its Newmark integrator at its
example's 1e-4 s step, on the full model and pseudo-modally reduced to 12 modes (its example's
reduction); rotordrop with the rotor converted (AMBs at the bearings, touch-down bearings at
nodes 12 and 22), its drop of 1 s on RK4 at 1 us and on the adaptive solver.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("verification/ross_speed.json"))
    parser.add_argument("--duration", type=float, default=1.0)
    args = parser.parse_args()
    from rotordrop import simulate
    from rotordrop.rotors import Rotor
    from rotordrop.rotors.from_ross import import_ross
    ross = import_ross()
    model = ross.rotor_example_with_damping()
    bearings = sorted(b.n for b in model.bearing_elements)
    rotor = Rotor.from_ross(model, tdb_nodes=(12, 22), amb_nodes=bearings,
                            speed=1200 * np.pi / 30, name="damped-example")
    out = {"model": "ross.rotor_example_with_damping()", "ross_coordinates": int(model.ndof),
           "rotordrop_coordinates": rotor.matrices.n,
           "rotordrop_modes_kept": rotor.provenance["flexible_modes_kept"],
           "duration_s": args.duration}
    # rotordrop: compile first (a 1 ms run), then time the 1 s drops
    for solver in ("rk4", "adaptive"):
        simulate(rotor=rotor, control="none", duration=1e-3, rrd=False, solver=solver)
        start = time.perf_counter()
        r = simulate(rotor=rotor, control="none", duration=args.duration, rrd=False,
                     record_every=100, solver=solver)
        out[f"rotordrop_{solver}_s"] = time.perf_counter() - start
        out[f"rotordrop_{solver}_status"] = r.metrics["status"]
    disks = [d.n for d in model.disk_elements]
    t = np.arange(0.0, args.duration, 1e-4)
    for label, extra in (("full", {}), ("12_modes", {"model_reduction": {"num_modes": 12}})):
        start = time.perf_counter()
        model.run_rubbing(n=12, distance=7.95e-5, contact_stiffness=1.1e6, contact_damping=40,
                          friction_coeff=0.3, torque=False, node=disks,
                          unbalance_magnitude=[5e-4, 0], unbalance_phase=[-np.pi / 2, 0],
                          speed=1200 * np.pi / 30, t=t, **extra)
        out[f"ross_rubbing_{label}_s"] = time.perf_counter() - start
    out["ross_step_s"] = 1e-4
    print(json.dumps(out, indent=1))
    args.out.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
