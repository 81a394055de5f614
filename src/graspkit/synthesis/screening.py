"""The simulator's part of the hand search: candidates' motions settled, then validated.

A :class:`Candidate` is a grasp :func:`graspkit.synthesis.hand_search` keeps, with the motions
it may be replayed with. :func:`keep_settled` replays the best candidates' staging under the
protocol with no disturbance (:func:`settling`) and keeps those with a motion that leaves the
object in place; :func:`keep_held` replays them under every disturbance until enough have
held (docs/conventions.md §12).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit.scene import Evaluation
from graspkit.sim.benchmark_files import BenchmarkGrasp
from graspkit.sim.protocol import DexGraspBench, SimResult

if TYPE_CHECKING:
    from graspkit.kinematics.handgrasp import HandGrasp

__all__ = ["SETTLE_POOL", "Candidate", "keep_held", "keep_settled", "record", "settling"]

SETTLE_POOL = 2
"""How many more candidates than are wanted the settling keeps before it picks the steadiest:
the object's motion while a grasp settles predicts its hold better than ε (of the Shadow and
Allegro hands' settled force-closure grasps on four hard YCB objects, 71 % of those that moved
the object less than 1 mm held, 32 % of those that moved it 3–10 mm, 7 % beyond 1 cm)."""


@dataclass
class Candidate:
    """A candidate the search keeps: its rank, pose, evaluation, postures and how it began."""

    rank: tuple[float, float]  # ε, −(least closing μ)
    pose: NDArray[np.float64]
    result: Evaluation
    pregrasp: NDArray[np.float64]
    squeeze: NDArray[np.float64]
    self_penetration: float
    start: tuple  # surface point, approach normal, roll, opening posture
    motions: list[tuple[NDArray[np.float64], NDArray[np.float64]]]  # (pre-grasp, squeeze)
    settled_motion: float = np.inf  # the object's motion in its settling, over the limits

    @property
    def steadiness(self) -> tuple[bool, float]:
        """Sort key of the settled: force closure first, then the least settling motion."""
        return (not self.result.closure.is_closure, self.settled_motion)


def settling(protocol: DexGraspBench) -> DexGraspBench:
    """The protocol's staging alone: no disturbance, then one check interval at rest.

    The benchmark replays the same staging (pre-grasp → grasp → squeeze, from a fresh reset)
    before every disturbance, so a grasp whose staging already moves the object beyond the
    protocol's ``max_displacement`` or ``max_rotation`` fails under each of them: this run, a
    sixth of one disturbance's steps, finds that out first (docs/conventions.md §12).
    """
    rest = protocol.check_every * protocol.timestep
    return replace(protocol, disturbances=((0.0,) * 6,), hold_time=rest)


def keep_settled(
    ranked: list[Candidate], wanted: int, protocol: DexGraspBench, workers: int | None
) -> tuple[list[Candidate], int]:
    """The steadiest of ``ranked`` whose staging holds the object, and how many were tried.

    Each candidate, best first, tries its motions in turn (the pre-grasp backed off, then
    none; the squeeze's shares from the largest,
    :data:`~graspkit.synthesis.palm_search.SQUEEZE_SHARES`) under :func:`settling` and
    keeps the first that leaves the object in place; one none of whose motions does is
    dropped. Candidates go as many at a time as are still needed until
    :data:`SETTLE_POOL` times ``wanted`` have passed (or none is left). The passing ones come
    back force closure first, then by how little the object moved while they settled (the
    larger of its displacement and its rotation, each over the protocol's limit), each with
    the motion that passed.
    """
    from graspkit.sim import evaluate as simulate

    staging = settling(protocol)
    pool = SETTLE_POOL * wanted
    passed: list[Candidate] = []
    tried = 0
    while tried < len(ranked) and len(passed) < pool:
        batch = ranked[tried : tried + pool - len(passed)]
        tried += len(batch)
        pending = list(range(len(batch)))
        for turn in range(max(len(k.motions) for k in batch)):
            pending = [i for i in pending if turn < len(batch[i].motions)]
            if not pending:
                break
            records = [record(batch[i].result.grasp, *batch[i].motions[turn]) for i in pending]
            outcome = simulate(records, protocol=staging, workers=workers)
            motion = np.maximum(  # the one load's, each over the protocol's limit
                outcome.displacement[:, 0] / protocol.max_displacement,
                outcome.rotation[:, 0] / protocol.max_rotation,
            )
            for row, index in enumerate(pending):
                if outcome.success[row]:
                    kept = batch[index]
                    kept.pregrasp, kept.squeeze = kept.motions[turn]
                    kept.settled_motion = float(motion[row])
            pending = [i for i, ok in zip(pending, outcome.success, strict=True) if not ok]
        passed += [kept for kept in batch if np.isfinite(kept.settled_motion)]
    return sorted(passed, key=lambda kept: kept.steadiness), tried


def keep_held(
    ranked: list[Candidate], top: int, protocol: DexGraspBench, workers: int | None, settle: bool
) -> tuple[list[Candidate], SimResult | None, int, int, int]:
    """Simulate ``ranked`` best first, ``top`` at a time, until ``top`` have held.

    With ``settle`` each batch is the steadiest of the next candidates whose staging holds
    (:func:`keep_settled`). Returns the held ones (best first, at most ``top``), their
    simulation, and how many were settled, simulated and held.
    """
    from graspkit.sim import evaluate as simulate

    held: list[tuple[Candidate, int, SimResult]] = []
    simulated = position = 0
    while position < len(ranked) and len(held) < top:
        if settle:
            batch, tried = keep_settled(ranked[position:], top, protocol, workers)
        else:
            batch, tried = ranked[position : position + top], min(top, len(ranked) - position)
        position += tried
        if not batch:
            continue
        records = [record(k.result.grasp, k.pregrasp, k.squeeze) for k in batch]
        outcome = simulate(records, protocol=protocol, workers=workers, stop_at_failure=True)
        held.extend((k, i, outcome) for i, k in enumerate(batch) if outcome.success[i])
        simulated += len(batch)
    settled = position if settle else 0
    count = len(held)
    held = held[:top]
    if not held:
        return [], None, settled, simulated, 0
    parts = [(outcome, index) for _, index, outcome in held]
    simulation = SimResult(
        *(np.stack([getattr(o, f.name)[i] for o, i in parts]) for f in fields(SimResult))
    )
    return [k for k, _, _ in held], simulation, settled, simulated, count


def record(grasp: HandGrasp, pregrasp: NDArray, squeeze: NDArray) -> BenchmarkGrasp:
    """A hand grasp as the benchmark stores it, with the pre-grasp and squeeze given."""
    return BenchmarkGrasp.from_hand_grasp(grasp, pregrasp=pregrasp, squeeze=squeeze)
