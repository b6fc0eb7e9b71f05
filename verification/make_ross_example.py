"""Make the shipped rotors ``ross-example`` and ``ross-example-bearings``
(rotordrop/rotors/shipped/, TOML and .npz each) from ROSS's ``rotor_example()``: needs
``pip install 'rotordrop[ross]'``.

    python verification/make_ross_example.py [--out rotordrop/rotors/shipped/ross-example]

ROSS's example rotor: a 1.5 m steel shaft of 50 mm on 7 nodes, two disks of 32.6 kg at nodes 2
and 4, two bearings (kxx 1e6, kyy 8e5 N/m) at the ends, nodes 0 and 6. rotordrop's choices, not
ROSS's (written into the file's [provenance]):

- the bearings at nodes 0 and 6 become the AMBs that fail; touch-down bearings at nodes 1 and 5;
- a running speed of 600 rad/s (ROSS's example has none): between the rotor's first bending
  modes on its bearings (115 and 170 Hz at 600 rad/s) and above its rigid-body ones (15 and
  45 Hz);
- each disk unbalanced to balance quality grade G 2.5 at that speed (ISO 21940-11: e = 2.5 mm/s
  / omega): me = m_disk x 2.5e-3 / 600 = 1.36e-4 kg m, at phases 0 and pi/2;
- each AMB's saturated pull (amb_capacity, one magnet) twice its plane's share of the weight,
  so that the magnetic actuator can lift it again (Table 1's 72 N is the paper's 5.6 kg rotor's).
"""

import argparse
import math
from pathlib import Path

from rotordrop.rotors import Rotor
from rotordrop.rotors.from_ross import import_ross

RUNNING_SPEED = 600.0
GRADE = 2.5e-3        # m/s, ISO 21940-11 balance quality grade G 2.5
TDB_NODES = (1, 5)
AMB_NODES = (0, 6)


def make(out: Path):
    ross = import_ross()
    model = ross.rotor_example()
    unbalances = [(d.n, d.m * GRADE / RUNNING_SPEED, phase)
                  for d, phase in zip(model.disk_elements, (0.0, math.pi / 2))]
    rotor = Rotor.from_ross("ross:rotor_example", tdb_nodes=TDB_NODES, amb_nodes=AMB_NODES,
                            speed=RUNNING_SPEED, unbalances=unbalances, name="ross-example")
    from rotordrop.params import Params
    from rotordrop.rotors.structure import build
    shares = build(rotor, Params()).weight_shares()
    changes = {f"amb.{name}.amb_capacity": round(2 * share, 1)
               for name, share in zip(rotor.amb, shares)}
    rotor = rotor.replace(changes)
    data = rotor.to_dict()
    data["rotor"]["description"] = ("ROSS's rotor_example(): 1.5 m shaft, two 32.6 kg disks, "
                                    "flexible; AMBs at the ends, touch-down bearings inside")
    data["provenance"].update({
        "made_by": "verification/make_ross_example.py",
        "running_speed": f"{RUNNING_SPEED:g} rad/s, rotordrop's choice (ROSS's example has "
                         "none)",
        "unbalances": f"each disk to balance grade G {GRADE * 1e3:g} at {RUNNING_SPEED:g} "
                      "rad/s (ISO 21940-11), phases 0 and pi/2: rotordrop's choice",
        "amb_capacity": "twice each plane's share of the weight: rotordrop's choice"})
    rotor = Rotor.from_dict(data, name="ross-example")
    return rotor.save(out)


def make_levitated(out: Path):
    """``ross-example-bearings``: the same rotor on ROSS's own bearings, kept as linear
    stations (the levitated rotor as ROSS sees it, for its Campbell diagram)."""
    rotor = Rotor.from_ross("ross:rotor_example", tdb_nodes=TDB_NODES, amb_nodes=(),
                            speed=RUNNING_SPEED, name="ross-example-bearings")
    data = rotor.to_dict()
    data["rotor"]["description"] = ("ROSS's rotor_example() on its own bearings (linear "
                                    "stations): the levitated rotor as ROSS sees it")
    data["provenance"]["made_by"] = "verification/make_ross_example.py"
    return Rotor.from_dict(data, name="ross-example-bearings").save(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).resolve().parent.parent / "rotordrop" / "rotors"
                        / "shipped" / "ross-example.toml")
    args = parser.parse_args()
    for path in (make(args.out),
                 make_levitated(args.out.with_name("ross-example-bearings.toml"))):
        print(f"wrote {path} and {path.with_suffix('.npz')}")


if __name__ == "__main__":
    main()
