"""DexGraspBench's own example grasps evaluated by graspkit, beside the benchmark's own answer.

    python benchmarks/bench_dexgraspbench.py --repo /path/to/DexGraspBench [--workers 2]
        [--their-python PYTHON] [--their-path DIR ...] [--limit N]

``--repo`` is a local copy of the benchmark's repository (github: JYChen18/DexGraspBench) with
the MuJoCo Menagerie Shadow hand meshes in ``third_party/mujoco_menagerie/shadow_hand`` (its
submodule). Its ``output/example_shadow/graspdata`` holds BODex's Shadow grasps on its example
objects (``assets/example_object``), made for ``assets/hand/shadow/right_hand.xml``. Nothing of
theirs is part of graspkit: the script reads them where they are.

graspkit reads the files (:func:`graspkit.sim.read_dexgraspbench`) and replays them under
:class:`graspkit.sim.DexGraspBench` (:func:`graspkit.sim.evaluate`). With ``--their-python``
(an interpreter with the versions the benchmark's README pins, ``mujoco==3.3.2`` and
``numpy==1.26.4``, and SciPy ≥ 1.14 (its slerp passes ``scalar_first``), ``omegaconf``,
``transforms3d``, ``qpsolvers``, ``torch`` and ``trimesh``; ``--their-path`` adds folders to its
``PYTHONPATH``, e.g. ``pip install --target`` ones. Its code does not run on NumPy 2, and under
MuJoCo 3.3.0 its grasps diverge: 2 of 400 held) the same files also go through the benchmark's own
``fcMocapEval._eval_simulate_under_extforce`` with its own configuration (``config/hand/
shadow.yaml``, ``config/task/eval.yaml``), in the same order, and the two answers are compared
file by file. Prints the success rates, the refusals, the object success rates, the agreement,
and simulated grasps per second of each.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from graspkit import hand, sim

THEIR_EVAL = r"""
import json, sys, types
from multiprocessing import Pool
sys.path.insert(0, "src")
package = types.ModuleType("task")  # their task/__init__ imports the plotting tasks too
package.__path__ = ["src/task"]
sys.modules["task"] = package
from omegaconf import OmegaConf
from task.eval_func.fc_mocap import fcMocapEval

CONFIG = OmegaConf.create({
    "setting": "fc", "grasp_dir": "unused", "eval_dir": "unused", "succ_dir": "unused",
    "hand": OmegaConf.load("config/hand/shadow.yaml"),
    "task": OmegaConf.load("config/task/eval.yaml"),
})

def one(path):
    held, moved, turned = fcMocapEval(path, CONFIG)._eval_simulate_under_extforce()
    return [bool(held), float(moved), float(turned)]

if __name__ == "__main__":
    files = json.loads(sys.stdin.read())
    with Pool(int(sys.argv[1])) as pool:
        print(json.dumps(pool.map(one, files)))
"""
"""The benchmark's own evaluation of a list of files, run by ``--their-python`` in ``--repo``:
each file's ``(succ_flag, delta_pos, delta_angle)`` (``100, 100`` for a refusal)."""


def summary(held: np.ndarray, refused: np.ndarray, files: list[Path]) -> str:
    """Grasp and object success rates (an object: a file's folder) and refusals."""
    folders: dict[Path, bool] = {}
    for file, ok in zip(files, held, strict=True):
        folders[file.parent] = folders.get(file.parent, False) or bool(ok)
    objects = sum(folders.values())
    return (
        f"success rate {np.mean(held):.3f} ({int(held.sum())} of {len(held)}), "
        f"{int(refused.sum())} refused, object success rate {objects / len(folders):.3f} "
        f"({objects} of {len(folders)})"
    )


def theirs(args: argparse.Namespace, files: list[Path]) -> tuple[np.ndarray, float]:
    """The benchmark's own answers ``(n, 3)`` for ``files`` and the seconds they took."""
    environment = dict(os.environ)
    extra = os.pathsep.join(str(Path(p).resolve()) for p in args.their_path)
    if extra:
        environment["PYTHONPATH"] = extra + os.pathsep + environment.get("PYTHONPATH", "")
    began = time.perf_counter()
    done = subprocess.run(
        [args.their_python, "-c", THEIR_EVAL, str(args.workers)],
        input=json.dumps([str(f.relative_to(args.repo)) for f in files]),
        cwd=args.repo,
        env=environment,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        sys.exit(f"the benchmark's evaluation failed:\n{done.stderr[-3000:]}")
    return np.array(json.loads(done.stdout.strip().splitlines()[-1])), time.perf_counter() - began


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repo", type=Path, required=True, help="DexGraspBench, with meshes")
    parser.add_argument("--grasps", default="output/example_shadow/graspdata")
    parser.add_argument("--hand", default="assets/hand/shadow/right_hand.xml")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--limit", type=int, help="only the first N files (sorted)")
    parser.add_argument("--their-python", help="run the benchmark's own evaluation with it")
    parser.add_argument("--their-path", action="append", default=[], help="PYTHONPATH for it")
    args = parser.parse_args()
    args.repo = args.repo.resolve()
    shadow = hand.load(args.repo / args.hand)
    grasps = sim.read_dexgraspbench(args.repo / args.grasps, shadow)[: args.limit]
    files = [g.file for g in grasps]
    print(f"{len(grasps)} grasp files of {args.grasps} on {args.hand}")
    began = time.perf_counter()
    ours = sim.evaluate(grasps, workers=args.workers)
    seconds = time.perf_counter() - began
    print(f"graspkit:      {summary(ours.success, ours.refused, files)}")
    print(f"  {len(grasps) / seconds:.2f} grasps per second on {args.workers} workers")
    pairs: dict[str, int] = {}
    for pair in ours.refusal[ours.refused]:
        pairs[str(pair)] = pairs.get(str(pair), 0) + 1
    for pair, count in sorted(pairs.items(), key=lambda item: -item[1]):
        print(f"  refused {count} x: {pair}")
    if args.their_python is None:
        print("DexGraspBench: not run (give --their-python, a MuJoCo 3.3 / NumPy 1.x Python)")
        return
    answers, their_seconds = theirs(args, files)
    held, moved = answers[:, 0].astype(bool), answers[:, 1]
    refused = moved >= 100.0  # its refusal: (False, 100, 100)
    print(f"DexGraspBench: {summary(held, refused, files)}")
    print(f"  {len(grasps) / their_seconds:.2f} grasps per second on {args.workers} workers")
    print(f"  graspkit is {their_seconds / seconds:.2f}x as fast on the same files and workers")
    same = held == ours.success
    print(
        f"agreement: {same.mean():.3f} ({int(same.sum())} of {len(same)}); graspkit held and "
        f"DexGraspBench lost {int(np.sum(ours.success & ~held))}, the reverse "
        f"{int(np.sum(~ours.success & held))}; refusals agree on "
        f"{int(np.sum(refused == ours.refused))} of {len(same)}"
    )
    for index in np.flatnonzero(~same)[:10]:
        print(
            f"  {files[index].relative_to(args.repo / args.grasps)}: graspkit "
            f"{'held' if ours.success[index] else 'lost'} "
            f"(largest motion {1e3 * np.nanmax(ours.displacement[index]):.1f} mm), "
            f"DexGraspBench {'held' if held[index] else 'lost'} (last motion "
            f"{1e3 * moved[index]:.1f} mm)"
        )


if __name__ == "__main__":
    main()
