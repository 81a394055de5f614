"""``python -m graspkit.cli``."""

from graspkit.cli import run

run()
