"""Regenerate the README's figures by running the CLI commands it shows with ``--plot``.

python docs/make_figures.py
"""

from __future__ import annotations

from pathlib import Path

from graspkit.cli import main

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "docs" / "figures"
COMMANDS = {
    "analyze": ["analyze", "examples/three_fingers_sphere.yaml"],
    "roll": ["roll", "examples/ball_square_loop.yaml"],
    "hand": ["hand", "three_finger", "--theta", "0.1,0.6,0.8,-0.2,0.5,0.9,0,0.7,0.6"],
    "search": ["search", "examples/objects/cup.stl", "--budget", "2000", "--top", "3"],
}


def generate() -> list[Path]:
    """Write one PNG per command of :data:`COMMANDS` into ``docs/figures``.

    Returns
    -------
    list of Path
        The pictures written.

    Raises
    ------
    SystemExit
        If a command fails.

    """
    FIGURES.mkdir(parents=True, exist_ok=True)
    written = []
    for name, command in COMMANDS.items():
        target = FIGURES / f"{name}.png"
        arguments = [str(ROOT / a) if a.startswith("examples/") else a for a in command]
        if main([*arguments, "--plot", str(target)]) != 0:
            raise SystemExit(f"graspkit {' '.join(command)} failed")
        written.append(target)
    return written


if __name__ == "__main__":
    for path in generate():
        print(path.relative_to(ROOT))
