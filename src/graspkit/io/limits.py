"""Limits on what spec files and command-line options may ask for. Imports nothing.

They keep every valid input inside the range where the library's computations stay finite and
finish in seconds; the parser reads them without importing the library.
"""

SPEC_LIMIT = 1e6
"""Largest magnitude of a number in a spec file or an option (SI units: m, N, N m, s), and the
inverse of the smallest positive scale. The library copes with larger scales (force programs are
solved in scaled units), but no grasp of a hand-held object needs them: such a number is almost
surely a unit mistake (millimetres for metres) or a typo, and is refused naming its field."""

MAX_EDGES = 64
"""Most edges of a linearised friction cone in a spec or on the command line."""

MAX_SAMPLES = 100_000
"""Most output times of a roll spec."""

MAX_MOTION = 1000.0
"""Largest total motion of a roll spec, ``Σ duration · (‖ω‖ + ‖v‖ / L)`` (rad, L the smallest
length of the two surfaces): about 160 turns, a few seconds of integration."""
