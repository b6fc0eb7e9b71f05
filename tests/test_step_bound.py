"""The bench's account of what holds the adaptive step (verification/bench.py, section 8),
against closed forms: the Dormand-Prince pair's stability function and its limit on the
imaginary axis."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import bench  # noqa: E402


def dp5_polynomial(z):
    # Hairer & Wanner, Solving ODEs II, IV.2: the 5th-order Dormand-Prince solution's
    # stability function, exp(z) to 5th order plus z^6 / 600
    return sum(z ** k / math.factorial(k) for k in range(6)) + z ** 6 / 600


@pytest.mark.parametrize("z", [-3.0, -1.0 + 2.0j, 0.5j, 2.5j, -0.1 + 3.2j, 1.0])
def test_dp5_gain_is_the_stability_polynomial(z):
    assert bench.dp5_gain(z) == pytest.approx(abs(dp5_polynomial(z)), rel=1e-12)


def test_dp5_stable_step_on_the_imaginary_axis_and_the_real_axis():
    # the first y at which the closed form's |R(iy)| exceeds 1, on a fine grid
    ys = np.linspace(1e-4, 4.0, 40001)
    gain = np.abs(dp5_polynomial(1j * ys))
    first_above = ys[np.argmax(gain > 1 + 1e-12)]
    assert bench.dp5_stable_step(1j * 1000.0) * 1000.0 == pytest.approx(first_above, abs=2e-3)
    # on the negative real axis DP5 is stable to h lambda = -3.31 (its documented radius)
    assert bench.dp5_stable_step(-1.0) == pytest.approx(3.307, abs=2e-3)
    # damping widens the interval: a mode of damping ratio 0.08 allows a longer step
    omega = 39600.0
    zeta = 0.083
    damped = complex(-zeta * omega, omega * math.sqrt(1 - zeta ** 2))
    assert bench.dp5_stable_step(damped) > bench.dp5_stable_step(1j * omega)
