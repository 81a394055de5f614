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

MAX_CONTACTS = 1_000
"""Most contacts of one grasp in a spec file or a ``--fingers`` option. A hand grasp has tens;
an analysis of 300 contacts already takes half a minute (the expanding polytope's support
function grows with the contacts) and a 3,000-contact spec once asked for 154 GiB."""

MAX_GRASPS = 10_000_000
"""Most grasps one command samples into a file (``sample -n``): about 4 GB of JSON."""

MAX_SEARCH_BUDGET = 10_000_000
"""Most metric evaluations of a contact search (``search --budget``): hours at the measured
thousands per second."""

MAX_HAND_BUDGET = 100_000
"""Most close-and-score evaluations of a hand search (``grasp --search --budget``,
``dataset --hand --per-object``): about nine hours at the measured three per second."""

MAX_PER_OBJECT = 100_000_000
"""Most grasps per object of a point-grasp dataset (``dataset --per-object``): 250,000
partitions of the default chunk; a larger request once spent a minute listing partitions."""

MAX_EPOCHS = 100_000
"""Most training epochs (``learn train --epochs``)."""

MAX_HOLD_TIME = 600.0
"""Longest simulated hold of one push (s) on the command line (``validate --hold-time``): about
two minutes of simulation per grasp; DexGraspBench holds each push for 2 s."""
