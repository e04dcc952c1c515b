"""Sample plans of a campaign: random (seeded), Latin hypercube (:mod:`scipy.stats.qmc`), grid.

A plan is a pure function of the campaign table: the same table (parameters, plan, samples,
seed) gives the same samples, whatever runs them. Sample ``i`` is row ``i`` of the plan. The
unit cube has one axis per correlation group (:func:`plan_columns`: a parameter's ``shared``
name, else its own): parameters of one group take the same quantile.
"""

from __future__ import annotations

import math

import numpy as np

from mbs_jitter.config.campaign import CampaignConfig, ParameterSpec

__all__ = ["unit_plan", "plan_values", "sample_values", "parameter_names", "plan_columns"]


def parameter_names(cfg: CampaignConfig) -> tuple[str, ...]:
    """The parameters in a fixed order (sorted by name: the plan's columns).

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    tuple of str
        the parameters' names, sorted.
    """
    return tuple(sorted(cfg.parameters))


def plan_columns(cfg: CampaignConfig) -> tuple[str, ...]:
    """The axes of the unit cube: the correlation groups (``shared`` name, else the parameter's), sorted.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    tuple of str
        the groups' names, sorted.
    """
    return tuple(sorted({spec.shared or name for name, spec in cfg.parameters.items()}))


def unit_plan(plan: str, n: int, d: int, seed: int) -> np.ndarray:
    """(n, d) points in the open unit cube.

    ``random``: ``numpy.random.default_rng(seed)``; ``lhs``: ``scipy.stats.qmc.LatinHypercube``
    (one point per stratum of each axis) with that generator; ``grid``: the cell centres
    ``(j + 0.5) / k`` of a ``k^d`` grid, ``k = ceil(n^(1/d))``, in lexicographic order, the first
    ``n`` of them.

    Parameters
    ----------
    plan : {'random', 'lhs', 'grid'}
        the plan.
    n : int
        number of points, at least 1.
    d : int
        number of axes, at least 1.
    seed : int
        seed of the generator (``random`` and ``lhs``).

    Returns
    -------
    ndarray, shape (n, d)
        the points.

    Raises
    ------
    ValueError
        ``n < 1``, ``d < 1`` or an unknown plan.
    """
    if n < 1 or d < 1:
        raise ValueError(f"a plan needs n >= 1 samples and d >= 1 parameters, got n = {n}, d = {d}")
    if plan == "random":
        return np.random.default_rng(seed).random((n, d))
    if plan == "lhs":
        from scipy.stats import qmc

        return qmc.LatinHypercube(d=d, rng=np.random.default_rng(seed)).random(n)
    if plan == "grid":
        k = max(1, math.ceil(n ** (1.0 / d) - 1e-9))
        idx = np.arange(n)
        digits = np.stack([(idx // k ** (d - 1 - j)) % k for j in range(d)], axis=1)
        return (digits + 0.5) / k
    raise ValueError(f"plan = {plan!r}: allowed are 'random', 'lhs', 'grid'")


def _map(spec: ParameterSpec, u: np.ndarray) -> np.ndarray:
    kind = spec.kind
    if kind == "uniform":
        return spec.low + u * (spec.high - spec.low)
    if kind == "normal":
        from scipy.stats import norm

        return spec.mean + spec.std * norm.ppf(u)
    if kind == "truncated_normal":
        from scipy.stats import truncnorm

        a, b = (spec.low - spec.mean) / spec.std, (spec.high - spec.mean) / spec.std
        return truncnorm.ppf(u, a, b, loc=spec.mean, scale=spec.std)
    vals = np.asarray(spec.values, float)
    return vals[np.minimum((u * vals.size).astype(int), vals.size - 1)]


def plan_values(cfg: CampaignConfig) -> np.ndarray:
    """Parameter values of the whole plan, columns in :func:`parameter_names` order.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    ndarray, shape (samples, d)
        row ``i`` the values of sample ``i``.
    """
    names = parameter_names(cfg)
    columns = plan_columns(cfg)
    u = unit_plan(cfg.plan, cfg.samples, len(columns), cfg.seed)
    col = {c: j for j, c in enumerate(columns)}
    return np.column_stack([_map(cfg.parameters[n], u[:, col[cfg.parameters[n].shared or n]]) for n in names])


def sample_values(cfg: CampaignConfig, index: int) -> dict[str, float]:
    """Parameter values of sample ``index`` (0 <= index < samples).

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.
    index : int
        the sample, row ``index`` of the plan.

    Returns
    -------
    dict of str to float
        each parameter's value.

    Raises
    ------
    ValueError
        ``index`` outside ``0 .. samples - 1``.
    """
    if not (0 <= int(index) < cfg.samples):
        raise ValueError(f"sample index {index} outside 0 .. {cfg.samples - 1}")
    row = plan_values(cfg)[int(index)]
    return {n: float(v) for n, v in zip(parameter_names(cfg), row)}
