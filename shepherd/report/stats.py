"""Statistics for reports: seeded bootstrap intervals and rliable's probability of improvement.

Definitions follow rliable (Agarwal et al. 2021, "Deep RL at the Edge of the Statistical
Precipice"): percentile bootstrap confidence intervals, stratified bootstrap (runs are
resampled within each group), and the probability of improvement P(X > Y) as the
Mann-Whitney U statistic normalised to [0, 1], ties counting one half.
"""

from __future__ import annotations

import numpy as np

DEFAULT_RESAMPLES = 2000


#: Compositions with fewer seeds are flagged in the report: their bootstrap interval is
#: not a confidence interval worth the name.
FEW_SEEDS = 5


def few_seeds(n: int) -> str:
    """What the report's 95% intervals are for a composition of `n` seeds (n < FEW_SEEDS).

    A percentile bootstrap over n seeds draws n means of n of them: it never leaves the
    seeds' range, and with 2 or 3 seeds its 2.5% and 97.5% percentiles are the lowest and
    highest seed (all n draws one seed has probability n^-n, 25% and 3.7%, above 2.5%)."""
    if n < 2:
        return f"{n} seed: no interval, the band and the CI are that seed's value"
    if n <= 3:
        return f"{n} seeds: the 95% interval is the seeds' min to max, not a confidence interval"
    return (
        f"{n} seeds: the 95% bootstrap interval lies within the seeds' min to max and "
        "understates the uncertainty"
    )


def seeds_label(n: int) -> str:
    """A figure legend's seed count, with what its band is when the seeds are few."""
    if n >= FEW_SEEDS:
        return f"{n} seeds"
    return {
        1: "1 seed (!): no band",
        2: "2 seeds (!): band = min-max",
        3: "3 seeds (!): band = min-max",
    }.get(n, f"{n} seeds (!): few")


def bands_note(seed_counts) -> str:
    """What a figure's bands are, for compositions of these seed counts: a title's tail
    that agrees with the legend's `seeds_label` (1 seed: no band; 2-3: min to max)."""
    counts = set(int(n) for n in seed_counts)
    if counts <= {1}:
        return "no bands (1 seed each)"
    if counts <= {2, 3}:
        return "bands: the seeds' min to max"
    caveats = ["min to max with 2-3 seeds"] if counts & {2, 3} else []
    caveats += ["none with 1"] if 1 in counts else []
    return "bands: 95% bootstrap CI over seeds" + (f" ({', '.join(caveats)})" if caveats else "")


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """(..., T) -> (..., T) trailing mean over the last `window` steps (fewer at the start)."""
    if window < 1:
        raise ValueError(f"window must be a positive integer, got {window!r}")
    csum = np.cumsum(values, axis=-1, dtype=np.float64)
    out = csum.copy()
    out[..., window:] -= csum[..., :-window]
    counts = np.minimum(np.arange(1, values.shape[-1] + 1), window)
    return out / counts


def bootstrap_mean_ci(
    samples: np.ndarray,
    rng: np.random.Generator,
    resamples: int = DEFAULT_RESAMPLES,
    level: float = 0.95,
    chunk: int = 250,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs and its percentile bootstrap interval, per column.

    Args:
        samples: (R, ...) one row per run (e.g. a curve per run).
        rng: the generator (seeded by the caller, so reports are reproducible).

    Returns:
        mean, low, high, each of shape samples.shape[1:]. With one run the interval is
        that run's value.
    """
    samples = np.asarray(samples, np.float64)
    mean = samples.mean(axis=0)
    runs = len(samples)
    if runs < 2:
        return mean, mean.copy(), mean.copy()
    means = []
    for start in range(0, resamples, chunk):  # chunks keep (B, R, ...) small
        b = min(chunk, resamples - start)
        index = rng.integers(0, runs, size=(b, runs))
        means.append(samples[index].mean(axis=1))
    means = np.concatenate(means)
    tail = (1 - level) / 2 * 100
    low, high = np.full_like(mean, np.nan), np.full_like(mean, np.nan)
    defined = np.isfinite(mean)  # curve points before the first full window are NaN
    low[defined], high[defined] = np.percentile(means[:, defined], [tail, 100 - tail], axis=0)
    return mean, low, high


def stratified_bootstrap_ci(
    groups: list[np.ndarray],
    statistic,
    rng: np.random.Generator,
    resamples: int = DEFAULT_RESAMPLES,
    level: float = 0.95,
):
    """A statistic of several groups of runs and its stratified percentile bootstrap interval.

    Args:
        groups: G arrays of per-run scores (one array per group; sizes may differ).
        statistic: callable(list of G arrays) -> float.

    Returns:
        (point estimate, low, high).
    """
    groups = [np.asarray(g, np.float64) for g in groups]
    point = float(statistic(groups))
    values = np.empty(resamples)
    for b in range(resamples):
        values[b] = statistic([g[rng.integers(0, len(g), len(g))] for g in groups])
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(values, [tail, 100 - tail])
    return point, float(low), float(high)


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y): over all pairs (x_i, y_j), 1 if x_i > y_j, 1/2 if equal, 0 otherwise."""
    x, y = np.asarray(x, np.float64)[:, None], np.asarray(y, np.float64)[None, :]
    return float(((x > y) + 0.5 * (x == y)).mean())


def difference_of_sums(groups: list[np.ndarray]) -> float:
    """mean(group 0) - sum of the means of the other groups."""
    return float(groups[0].mean() - sum(g.mean() for g in groups[1:]))
