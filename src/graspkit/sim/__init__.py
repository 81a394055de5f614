"""Simulated validation: does a grasp hold in MuJoCo? (docs/conventions.md §13).

``sim.evaluate(grasp, obj=None, protocol=None, seed=0)`` replays hand grasps (from a scene) or
point-contact grasps under DexGraspBench's protocol (:class:`DexGraspBench`) and returns a
:class:`SimResult`. :func:`read_dexgraspbench` and :func:`write_dexgraspbench` read and write
the benchmark's grasp files (:class:`BenchmarkGrasp`); :func:`pregrasp_posture` and
:func:`pressing_posture` derive a hand grasp's pre-grasp and squeeze. :func:`step_response` is
the point world's linear model, a second model that explains what static tests miss.
"""

from graspkit.sim.benchmark_files import BenchmarkGrasp, read_dexgraspbench, write_dexgraspbench
from graspkit.sim.linear import StepResponse, step_response
from graspkit.sim.postures import pregrasp_posture
from graspkit.sim.pressing import pressing_posture
from graspkit.sim.protocol import AXIS_FORCES, DexGraspBench, SimResult
from graspkit.sim.replay import evaluate

__all__ = [
    "AXIS_FORCES",
    "BenchmarkGrasp",
    "DexGraspBench",
    "SimResult",
    "StepResponse",
    "evaluate",
    "pregrasp_posture",
    "pressing_posture",
    "read_dexgraspbench",
    "step_response",
    "write_dexgraspbench",
]
