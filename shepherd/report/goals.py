"""Goal tasks' scores (PointMaze, pointmass; shepherd/env/goal/vector.py) per run and per
composition: the success rate per episode (success at an episode's last step, as SAC+HER
is scored), the touched rate (the goal reached at any step of the episode) and goals
reached per 1,000 steps (the lifelong protocol's score).

A goal task's steps file (store.GOAL_SCHEMA): green = 1 on the step the point enters the
goal region, reset = True on the step that ended an episode, success = within the region
after the step. Only completed episodes count: a run's trailing partial episode has no
last step yet, and a lifelong run has no episodes at all.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shepherd.report.stats import bootstrap_mean_ci


@dataclass
class GoalRun:
    """One goal-task run reduced: scores and curves sampled at the report's points."""

    episodes: int  # completed episodes
    longest: int  # the longest completed episode in steps (0: none)
    success_rate: float  # share of the completed episodes ending at the goal (NaN: none)
    touched_rate: float  # share of them in which the goal was reached at all (NaN: none)
    final_success: float  # success rate of the episodes ending in the tail (NaN: none)
    goals_per_1000: float  # goals reached per 1,000 steps over the whole run
    late_goals: float  # the same over the last 10% of the steps
    reward_per_step: float
    success: np.ndarray = field(repr=False)  # (P,) success rate in the trailing window
    touched: np.ndarray = field(repr=False)  # (P,) touched rate in the trailing window
    goals: np.ndarray = field(repr=False)  # (P,) goals per 1,000 steps, trailing window


def episode_marks(reset: np.ndarray, success: np.ndarray):
    """(T,) bool reset and success -> (ended, won, touched), (T,) float arrays that are
    nonzero only on the last step of a completed episode: 1 there; 1 if the episode ends
    at the goal; 1 if the goal was reached at any of its steps."""
    reset, success = np.asarray(reset, bool), np.asarray(success, bool)
    ends = np.flatnonzero(reset)
    starts = np.concatenate([[0], ends[:-1] + 1]).astype(np.int64)
    hits = np.concatenate([[0], np.cumsum(success, dtype=np.int64)])
    touched = np.zeros(len(reset))
    touched[ends] = hits[ends + 1] > hits[starts]
    return reset.astype(np.float64), (reset & success).astype(np.float64), touched


def trailing_sums(values: np.ndarray, window: int, at: np.ndarray) -> np.ndarray:
    """(T,) values -> (len(at),) sums over the steps (a - window, a] for each a in `at`
    (0-based; fewer steps before the first full window)."""
    csum = np.concatenate([[0.0], np.cumsum(values, dtype=np.float64)])
    return csum[at + 1] - csum[np.maximum(at + 1 - window, 0)]


def share_curve(marks, ended, window: int, at: np.ndarray) -> np.ndarray:
    """(P,) share of the episodes ending in each trailing window that `marks` marks; NaN
    where none ends or before the first full window (a lone early episode would spike)."""
    n = trailing_sums(ended, window, at)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = trailing_sums(marks, window, at) / n
    share[(n == 0) | (at < window - 1)] = np.nan
    return share


def _share(marks: np.ndarray, ended: np.ndarray) -> float:
    n = ended.sum()
    return float(marks.sum() / n) if n else np.nan


def reduce_goal(reward, green, reset, success, window: int, at: np.ndarray) -> GoalRun:
    """(T,) columns of one run -> its GoalRun, curves at the 0-based steps `at`.

    The success curves' window is the report's, or the longest episode if that is longer,
    so every full window holds an episode's end; the final success rate is over the
    episodes ending in the last 10% of the steps, or the last episode's length if longer
    (a 2,000-step run of 300-step episodes has no end in its last 200 steps)."""
    ended, won, touched = episode_marks(reset, success)
    ends = np.flatnonzero(ended)
    longest = int(np.diff(ends, prepend=-1).max()) if len(ends) else 0
    t = len(reward)
    tail = max(1, t // 10)
    final = max(tail, longest)
    green = np.asarray(green, np.float64)
    goals = 1000.0 * trailing_sums(green, window, at) / window
    goals[at < window - 1] = np.nan
    episode_window = max(window, longest)
    return GoalRun(
        episodes=len(ends),
        longest=longest,
        success_rate=_share(won, ended),
        touched_rate=_share(touched, ended),
        final_success=_share(won[t - final :], ended[t - final :]),
        goals_per_1000=1000.0 * float(green.sum()) / t,
        late_goals=1000.0 * float(green[t - tail :].mean()),
        reward_per_step=float(np.mean(reward, dtype=np.float64)),
        success=share_curve(won, ended, episode_window, at),
        touched=share_curve(touched, ended, episode_window, at),
        goals=goals,
    )


def episodic(groups: dict) -> bool:
    """Whether a folder's runs play in episodes (env.protocol episodic) or have any."""
    return any(
        (r.config.get("env") or {}).get("protocol", "episodic") != "lifelong" or r.goal.episodes
        for runs in groups.values()
        for r in runs
    )


def mean_ci(values, rng: np.random.Generator, resamples: int) -> tuple[float, float, float]:
    """(S,) per-seed values -> mean and 95% bootstrap CI over the seeds with a value (NaN:
    a seed without completed episodes); all NaN if none has one."""
    values = np.asarray(values, np.float64)
    values = values[np.isfinite(values)]
    if not len(values):
        return np.nan, np.nan, np.nan
    mean, low, high = bootstrap_mean_ci(values[:, None], rng, resamples)
    return float(mean[0]), float(low[0]), float(high[0])


def _mean(values) -> float:
    """The mean over the seeds with a value (NaN if none has one)."""
    values = np.asarray(values, np.float64)
    return float(values[np.isfinite(values)].mean()) if np.isfinite(values).any() else np.nan


def summary_table(groups: dict, rng: np.random.Generator, resamples: int) -> pd.DataFrame:
    """Per composition (groups: name -> runs with a `goal`): seeds, episodes per seed, final
    and overall success rates, touched rate, goals per 1,000 steps (overall and over the
    last 10%) with 95% bootstrap CIs, reward per step, wall seconds. A lifelong folder
    (no episodes) keeps only the goals and reward columns."""
    with_episodes = episodic(groups)
    rows = []
    for name, runs in groups.items():
        goal = [r.goal for r in runs]
        row = {"composition": name, "seeds": len(runs)}
        if with_episodes:
            final = mean_ci([g.final_success for g in goal], rng, resamples)
            row |= {
                "episodes": float(np.mean([g.episodes for g in goal])),
                "final_success": final[0],
                "final_success_ci_low": final[1],
                "final_success_ci_high": final[2],
                "success_rate": _mean([g.success_rate for g in goal]),
                "touched_rate": _mean([g.touched_rate for g in goal]),
            }
        overall = mean_ci([g.goals_per_1000 for g in goal], rng, resamples)
        late = mean_ci([g.late_goals for g in goal], rng, resamples)
        row |= {
            "goals_per_1000": overall[0],
            "goals_ci_low": overall[1],
            "goals_ci_high": overall[2],
            "goals_per_1000_last_10pct": late[0],
            "late_goals_ci_low": late[1],
            "late_goals_ci_high": late[2],
            "reward_per_step": float(np.mean([g.reward_per_step for g in goal])),
            "wall_seconds": float(np.nanmean([r.wall for r in runs])),
        }
        rows.append(row)
    return pd.DataFrame(rows)


SUCCESS_NOTE = (
    "Success rate: the share of completed episodes that end within the goal region (success "
    "at the episode's last step); final: of the episodes ending in the last 10% of the steps "
    "(or one episode's length, if longer), mean over the seeds with such episodes and a 95% "
    "percentile bootstrap interval. Touched rate: the share in which the goal was reached "
    "at any step. Episodes: completed episodes per seed. "
)
GOALS_NOTE = (
    "Goals per 1,000 steps: goals reached (the point entering the goal region) per 1,000 "
    "steps, over the whole run and over its last 10%; mean over seeds with a 95% percentile "
    "bootstrap interval. Reward per step: the environment's mean reward."
)


def caption(groups: dict) -> list[str]:
    """The summary table's explanation, then a "- " note per composition without a
    completed episode."""
    if not episodic(groups):
        return [task(groups) + GOALS_NOTE]
    return [task(groups) + SUCCESS_NOTE + GOALS_NOTE] + [
        f"- {name}: no completed episode yet (runs of {runs[0].steps:,} steps): its success "
        "rates are NaN"
        for name, runs in groups.items()
        if not any(r.goal.episodes for r in runs)
    ]


def task(groups: dict) -> str:
    """What the runs play, e.g. "pointmass UMaze, episodic protocol, episodes of 300 steps. "."""
    runs = next(iter(groups.values()))
    env = runs[0].config.get("env") or {}
    maze = "a user's map" if env.get("maze_map") else env.get("maze", "?")
    longest = max((r.goal.longest for rs in groups.values() for r in rs), default=0)
    episodes = f", episodes of up to {longest:,} steps" if longest else ""
    return f"Task: {env.get('name')} {maze}, {env.get('protocol', 'episodic')} protocol{episodes}. "
