"""A search trial's intermediate values, reported from its first seed's run as it plays, and
the run stopped when the search's pruner says so (`TrialWatch`); `Watches` runs it beside
live tracking (tracking_live.LiveBatch).

The sweeper (hydra_plugins/shepherd_optuna, `hydra.sweeper.pruner`) sends the trial's
spec with the batch that holds its first seed:

- storage, study, trial: the Optuna study and the trial's number;
- pruner: the pruner's Hydra config (`_target_` and its arguments), used by should_prune;
- every: env steps between reports; seed: the seed whose run reports;
- value: callable((t,) rewards so far) -> the trial's metric as if the run ended there.

Only the first seed reports (Optuna keeps one value a step), so a search compares trials
on that seed's first t steps; a trial whose first seed is already stored is not pruned.
"""

from __future__ import annotations

import math

import numpy as np


class Pruned(Exception):
    """The search's pruner stopped the trial at `step` (its value there: `value`)."""

    def __init__(self, step: int, value: float):
        super().__init__(f"pruned at step {step:,} (value so far {value:.6g})")
        self.step, self.value = step, value


class TrialWatch:
    """Reports run `spec["seed"]`'s value every `spec["every"]` steps and raises Pruned when
    the trial should stop. Called as LiveBatch is: `watch(trace, done)` (lockstep kinds,
    columns (T, E)) or through `run(i)` (a deep run's recorder)."""

    def __init__(self, spec: dict, batch: dict):
        self.spec, self.every = spec, int(spec["every"])
        seeds = list(batch["seeds"])
        self.index = seeds.index(spec["seed"]) if spec["seed"] in seeds else None
        self._trial = None

    def trial(self):
        """The Optuna trial, loaded once (its study with the sweep's pruner)."""
        if self._trial is None:
            import optuna
            from hydra.utils import instantiate

            spec = self.spec
            study = optuna.load_study(
                study_name=spec["study"],
                storage=spec["storage"],
                pruner=instantiate(spec["pruner"]),
            )
            number = int(spec["trial"])
            trial_id = study._storage.get_trial_id_from_study_id_trial_number(
                study._study_id, number
            )
            self._trial = optuna.trial.Trial(study, trial_id)
        return self._trial

    def report(self, reward: np.ndarray, step: int) -> None:
        """Report the value of (step,) rewards at `step`; Pruned if the pruner says stop."""
        value = float(self.spec["value"](np.asarray(reward, dtype=np.float64)))
        trial = self.trial()
        trial.report(value, step)
        if trial.should_prune():
            raise Pruned(step, value)

    def __call__(self, trace, done: int) -> None:
        if self.index is not None:
            self.report(trace.reward[:done, self.index], done)

    def run(self, i: int):
        def watch(recorder) -> None:
            if i == self.index:
                self.report(recorder.reward[: recorder.t], recorder.t)

        watch.every = self.every
        return watch


class Watches:
    """Several watches as one (each called on its own `every`): what run_batch and
    run_deep take as `watch`."""

    def __init__(self, *watches):
        self.watches = [w for w in watches if w is not None]
        self.every = math.gcd(*(w.every for w in self.watches))

    def __call__(self, trace, done: int) -> None:
        for watch in self.watches:
            if done % watch.every == 0:
                watch(trace, done)

    def run(self, i: int):
        each = [w.run(i) for w in self.watches]

        def watch(recorder) -> None:
            for one in each:
                if recorder.t % one.every == 0:
                    one(recorder)

        watch.every = self.every
        return watch


def watches(*watches):
    """The watches given (None for none, the one itself for one)."""
    given = [w for w in watches if w is not None]
    return None if not given else given[0] if len(given) == 1 else Watches(*given)
