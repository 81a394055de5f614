"""``python -m graspkit.cli``."""

from graspkit.cli import run

if __name__ == "__main__":  # guarded: worker processes may import this module again
    run()
