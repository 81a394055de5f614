"""What a learned model was trained on, and the grasps it can only extrapolate to.

A model file records its training domain: the contact counts, contact models and friction
ranges of the grasps it learned from (:func:`domain_of`). :meth:`LearnedModel.predict` warns
(:class:`~graspkit.errors.LearnedDomainWarning`) for grasps outside it, and never predicts
closure where the contacts cannot give it: force closure needs ``G · FC = ℝᵖ``, the image of
a pointed cone of dimension ``Σ m_i``, which takes ``Σ m_i ≥ p + 1`` (seven force components in
3-D: three hard fingers, two soft ones, seven frictionless contacts; docs/conventions.md §6).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable

from graspkit.errors import LearnedDomainWarning
from graspkit.statics.grasp import Grasp


def domain_of(grasps: Iterable[Grasp]) -> dict:
    """The training domain of a set of grasp batches.

    Parameters
    ----------
    grasps : iterable of Grasp
        The batches trained on.

    Returns
    -------
    dict
        ``contacts`` (sorted contact counts), ``models`` (sorted model names) and ``mu`` /
        ``gamma`` (``[least, largest]`` over the frictional / torsional contacts, or None).

    """
    counts, names, mus, gammas = set(), set(), [], []
    for grasp in grasps:
        counts.add(grasp.num_contacts)
        for model in grasp.models:
            names.add(model.name)
            mus += [model.mu] if model.frictional else []
            gammas += [model.gamma] if getattr(model, "gamma", None) is not None else []
    return {
        "contacts": sorted(counts),
        "models": sorted(names),
        "mu": [min(mus), max(mus)] if mus else None,
        "gamma": [min(gammas), max(gammas)] if gammas else None,
    }


def is_domain(value: object) -> bool:
    """Whether ``value`` has the form :func:`domain_of` writes (a model file may be edited)."""
    if not isinstance(value, dict) or set(value) != {"contacts", "models", "mu", "gamma"}:
        return False
    counts, names = value["contacts"], value["models"]
    spans = [value["mu"], value["gamma"]]
    return (
        isinstance(counts, list)
        and all(isinstance(c, int) and not isinstance(c, bool) for c in counts)
        and isinstance(names, list)
        and all(isinstance(n, str) for n in names)
        and all(
            span is None
            or (
                isinstance(span, list)
                and len(span) == 2
                and all(isinstance(v, int | float) and not isinstance(v, bool) for v in span)
            )
            for span in spans
        )
    )


def warn_outside(domain: dict | None, grasp: Grasp, source: str) -> None:
    """Warn once if ``grasp`` lies outside ``domain`` (none recorded: nothing to compare).

    Parameters
    ----------
    domain : dict or None
        :func:`domain_of` of the training grasps.
    grasp : Grasp
        The grasps predicted.
    source : str
        The model file, for the message.

    """
    if not domain:
        return
    outside = []
    if grasp.num_contacts not in domain["contacts"]:
        outside.append(f"{grasp.num_contacts} contacts (trained on {_listed(domain['contacts'])})")
    names = sorted({model.name for model in grasp.models} - set(domain["models"]))
    if names:
        outside.append(f"{', '.join(names)} contacts (trained on {_listed(domain['models'])})")
    for key in ("mu", "gamma"):
        values = [getattr(m, key) for m in grasp.models if getattr(m, key, None) is not None]
        span = domain.get(key)
        if values and span and not span[0] <= min(values) <= max(values) <= span[1]:
            outside.append(
                f"{key} {min(values):g} to {max(values):g} (trained on {span[0]:g} to {span[1]:g})"
            )
    if outside:
        warnings.warn(
            f"{source}: these grasps lie outside what the model was trained on: "
            f"{'; '.join(outside)}; its predictions for them are extrapolations",
            LearnedDomainWarning,
            stacklevel=3,
        )


def closure_impossible(grasp: Grasp) -> bool:
    """Whether the contacts have too few force components for closure: ``Σ m_i < p + 1``.

    The same for every grasp of a batch (contact models are per contact, not per grasp).
    """
    return sum(grasp.sizes) < grasp.wrench_dim + 1


def _listed(values: list) -> str:
    return ", ".join(str(v) for v in values)
