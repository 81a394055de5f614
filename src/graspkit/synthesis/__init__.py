"""Grasp synthesis on objects: antipodal pairs, random grasps, the ε search, the hand search.

:func:`antipodal` draws surface points and keeps pairs whose connecting line lies inside both
friction cones (the two-finger force-closure test of Nguyen). :func:`random_grasps` draws
k-finger grasps of independent uniform contacts. :func:`search` looks for k-finger grasps
maximising ε (``docs/conventions.md §8``) by parallel stochastic hill climbing on the surface:
a population of random grasps, each step moving one finger of every member to a nearby surface
point (a Gaussian step projected back with ``closest``) or, early on, trying a fresh random
grasp, keeping the change when the metric improves; the step shrinks as the budget runs out and
the better half of the population periodically replaces the worse half. Every proposal is one
grasp, scored in a batched call, and ``budget`` counts them. With ``proposer="learned"`` the
learned model of :mod:`graspkit.learn` proposes instead: it ranks many random grasps by
predicted ε, polishes the best on the prediction, and the metric scores the ``budget`` it ranks
highest (docs/conventions.md §16; imported only then, so the ``learn`` extra is needed only
then). :func:`hand_search` searches palm poses of a real hand around the object, closes the
hand and scores the grasp it makes (docs/conventions.md §12).

**Contact spacing.** Fingers have a size, so every contact-level function takes
``min_spacing``: the least distance between two contacts of a grasp. It is *enforced*: every
grasp returned has all its contact pairs at least ``min_spacing`` apart. Random grasps meet it
by rejection (a grasp with two contacts too close is replaced whole, so the grasps stay uniform
given the constraint); a search discards the proposals that break it unscored (they still count
towards the budget, and :attr:`SearchResult.rejected` says how many there were). When rejection
cannot meet it, an :class:`~graspkit.errors.InputError` names ``min_spacing`` and says how many
grasps still violate it.

**Seeds** are integers ``≥ 0``; the same seed gives the same result. Defaults (fingers, budget,
seed, cone edges, friction) are those of :mod:`graspkit.defaults`, shared with the command line.

Measured (``benchmarks/bench_synthesis.py``: 3,000 evaluations, 3 seeds, HardFinger(0.5),
torque scale = the object's largest radius): after 2,000 evaluations the search's best ε beats
the best of as many random grasps on every shipped object and the sphere (cup 0.146 vs 0.109,
L-bracket 0.118 vs 0.096, torus 0.178 vs 0.100), and it reaches 95 % of the best value either
found in 800–2,200 evaluations, where random sampling never does within 3,000.

One module per job:

- :mod:`~graspkit.synthesis.sampling`: :func:`random_grasps`, :func:`antipodal` and the
  rejection sampling that spaces contacts;
- :mod:`~graspkit.synthesis.contact_search`: :func:`search` and :class:`SearchResult`;
- :mod:`~graspkit.synthesis.climb`: the climb, the default proposer;
- :mod:`~graspkit.synthesis.learned`: the learned proposer;
- :mod:`~graspkit.synthesis.palm_search`: :func:`hand_search`, :class:`HandSearchResult` and
  :func:`default_palm_pose`;
- :mod:`~graspkit.synthesis.hand_priors`: :func:`hand_priors`, a hand's approach axis, opening
  posture and pads inferred from its model;
- :mod:`~graspkit.synthesis.refinement`: the Gauss–Newton refinement of palm and joints.
"""

from graspkit.synthesis.climb import (
    ELITISM_PERIOD,
    ELITISM_START,
    EXPLORATION,
    STEP_END,
    STEP_START,
)
from graspkit.synthesis.contact_search import (
    METRICS,
    POPULATION,
    PROPOSERS,
    TOP,
    Progress,
    SearchResult,
    search,
)
from graspkit.synthesis.hand_priors import HandPriors, hand_priors
from graspkit.synthesis.learned import LEARNED_CANDIDATES, LEARNED_STEPS
from graspkit.synthesis.palm_search import HandSearchResult, default_palm_pose, hand_search
from graspkit.synthesis.sampling import (
    ANTIPODAL_CANDIDATES,
    DRAW_BATCH,
    MAX_DRAWS_PER_GRASP,
    REJECTION_MARGIN,
    antipodal,
    random_grasps,
)

__all__ = [
    "ANTIPODAL_CANDIDATES",
    "DRAW_BATCH",
    "ELITISM_PERIOD",
    "ELITISM_START",
    "EXPLORATION",
    "LEARNED_CANDIDATES",
    "LEARNED_STEPS",
    "MAX_DRAWS_PER_GRASP",
    "METRICS",
    "POPULATION",
    "PROPOSERS",
    "REJECTION_MARGIN",
    "STEP_END",
    "STEP_START",
    "TOP",
    "HandPriors",
    "HandSearchResult",
    "Progress",
    "SearchResult",
    "antipodal",
    "default_palm_pose",
    "hand_priors",
    "hand_search",
    "random_grasps",
    "search",
]
