"""The paper's published results, held once: the largest and the mean radial force of its three
drops (Zhang & Xu, Energies 2024, 17, 3457, section 4.3; ``docs/model.md``, "The paper's
results"), which the tests, the discrepancy study and the report compare with."""

# N, by control law (fm = 40 N for velocity and whirl damping)
PAPER = {"none": {"max_radial_force_N": 11780.0, "mean_radial_force_N": 562.51},
         "velocity": {"max_radial_force_N": 1193.0, "mean_radial_force_N": 54.61},
         "whirl": {"max_radial_force_N": 1490.0, "mean_radial_force_N": 52.20}}


def paper_numbers() -> str:
    """The six numbers as text: max / mean of each case, in the order none, velocity, whirl."""
    return ", ".join(f"{case['max_radial_force_N']:g} / {case['mean_radial_force_N']:.2f}"
                     for case in PAPER.values())
