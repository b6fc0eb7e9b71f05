"""The named verification checks of ``nox -s verify``: :mod:`~rotordrop.checks.verification`
(RK4 against scipy and physics, the actuator, the energy audit) and
:mod:`~rotordrop.checks.adaptive_checks` (the adaptive solver against RK4).
"""
