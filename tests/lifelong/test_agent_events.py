"""Agent events and learned weights: applied at their step, nothing changed before it."""

import numpy as np
import pytest
from helpers import config

from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.harness.check_events import check_plan
from shepherd.harness.events import EventError, agent_events
from shepherd.harness.factory import make_agent
from shepherd.harness.runner import run_batch
from shepherd.lifelong.events import Add, Attention, Weights
from shepherd.lifelong.weights import GoalKindWeights

RULES = Rules(num_creeps=8)
SEEDS = [3, 4]


def _spec(**changes) -> dict:
    """The tuned Multi(3, 7) of lifelong_add, with `changes`."""
    cfg = config("agent=multi_3_7_23")
    spec = {**cfg["agent"], "name": "m", "resolutions": [3, 7], "priorities": [0.25, 0.5]}
    spec["red_weights"] = [0, 0]
    return {**spec, **changes}


def _run(spec: dict, steps: int, env=None):
    env = env or WaterWorldVectorEnv(len(SEEDS), num_creeps=8, continuous=True)
    agent = make_agent(spec, RULES, SEEDS)
    return agent, run_batch(agent, env, SEEDS, steps)


ADD = {"step": 400, "add": 5, "priority": 1.0, "red_weight": -1}


@pytest.mark.slow
def test_before_its_event_a_run_is_the_run_without_it():
    _, plain = _run(_spec(), 600)
    for event in (ADD, {**ADD, "silent": True}):
        _, traced = _run(_spec(events=[event]), 600)
        np.testing.assert_array_equal(traced.reward[:400], plain.reward[:400])
        np.testing.assert_array_equal(traced.green[:400], plain.green[:400])
        assert not np.array_equal(traced.reward[400:], plain.reward[400:])


@pytest.mark.slow
def test_a_silent_shepherd_learns_what_a_member_learns_from_the_same_transitions():
    # a Multi(3, 7) run with a silent N5; a lone N5 fed the same transitions after the run
    steps = 299  # the event at 299 is applied before the act of step 299: not played
    agent, _ = _run(_spec(events=[{**ADD, "step": 299, "silent": True}]), steps)
    silent = agent.core.silent[0]
    assert silent.resolution == 5 and len(agent.core.shepherds) == 2
    env = WaterWorldVectorEnv(len(SEEDS), num_creeps=8, continuous=True)
    replay = make_agent(_spec(), RULES, SEEDS)
    lone = Shepherd(5, RULES, len(SEEDS), 0, **_shepherd_args(_spec()), red_weight=-1)
    obs, _ = env.reset(seed=SEEDS)
    for _ in range(steps):
        actions = replay.act(obs)
        next_obs, reward, _, _, info = env.step(actions)
        replay.learn(obs, actions, reward, next_obs, ~info["redealt"])
        lone.learn(obs, actions, reward, next_obs, ~info["redealt"])
        obs = next_obs
    np.testing.assert_array_equal(silent.q, lone.q)
    assert np.abs(lone.q).sum() > 0


def _shepherd_args(spec):
    from shepherd.harness.factory import _shepherd_args

    return {k: v for k, v in _shepherd_args(spec).items() if k != "red_weight"}


@pytest.mark.slow
def test_an_added_shepherd_is_fresh_or_has_learned_and_joins_at_its_step():
    fresh, _ = _run(_spec(events=[ADD]), 401)
    silent, _ = _run(_spec(events=[{**ADD, "silent": True}]), 401)
    for agent in (fresh, silent):
        assert [s.resolution for s in agent.core.shepherds] == [3, 7, 5]
        assert agent.core.priorities == [0.25, 0.5, 1.0]
        assert agent.core.shepherds[2].red_weight == -1
    # the fresh one has learned from step 400's transition only; the silent one from 401
    assert np.count_nonzero(silent.core.shepherds[2].q) > 20 * np.count_nonzero(
        fresh.core.shepherds[2].q
    )
    before, _ = _run(_spec(events=[ADD]), 400)
    assert len(before.core.shepherds) == 2 and not before.core.silent


@pytest.mark.slow
def test_remove_priorities_weights_and_attention_events():
    events = [
        {"step": 5, "priorities": [1.0, 0.5]},
        {"step": 6, "red_weights": [-1, -0.5], "green_weight": 2.0},
        {"step": 7, "attention": {"value": 0.0, "box": [[0, 0], [0.5, 1]], "resolution": 7}},
        {"step": 8, "remove": 3},
    ]
    agent, _ = _run(_spec(events=events), 8)  # events of steps 0..7 applied
    core = agent.core
    assert core.priorities == [1.0, 0.5]
    assert [s.red_weight for s in core.shepherds] == [-1, -0.5]
    assert [s.green_weight for s in core.shepherds] == [2.0, 2.0]
    assert core.shepherds[0].attention is None
    attention = core.shepherds[1].attention.reshape(7, 7)  # row-major cells, x first
    centres = core.shepherds[1].grid.centres().reshape(7, 7, 2)
    x = centres[..., 0] / core.shepherds[1].grid.high[0]
    np.testing.assert_array_equal(attention == 0, x <= 0.5)
    agent, _ = _run(_spec(events=events), 9)
    assert [s.resolution for s in agent.core.shepherds] == [7]


def test_learned_weights_follow_the_rewards_of_each_kind():
    inner = MultiShepherd.of([3], RULES, 3, 0)
    weights = GoalKindWeights(inner, 2, learned=True, rate=0.5)
    # run 0: a green catch paying -1; run 1: a red paying +1 and a green on a re-deal
    # (the win bonus: not read); run 2: both kinds at once (ambiguous: not read)
    weights.observe(
        np.array([-1.0, 1.0, 0.0]), np.array([1, 0, 1]), np.array([0, 1, 1]), np.zeros(3, bool)
    )
    weights.observe(
        np.array([0.0, 6.0, 0.0]),
        np.array([0, 1, 0]),
        np.array([0, 0, 0]),
        np.array([False, True, False]),
    )
    np.testing.assert_array_equal(weights.estimates, [[0.0, -1.0], [1.0, 0.0], [1.0, -1.0]])
    weights.observe(
        np.array([-2.0, 0.0, 0.0]), np.array([2, 0, 0]), np.array([0, 0, 0]), np.zeros(3, bool)
    )
    np.testing.assert_array_equal(weights.estimates[0], [-0.5, -1.0])
    np.testing.assert_array_equal(
        weights.reads_good(), [[False, False], [True, False], [True, False]]
    )


def test_learned_weights_relabel_what_the_agent_sees_and_nothing_while_green_pays():
    inner = MultiShepherd.of([3], RULES, 2, 0)
    weights = GoalKindWeights(inner, 2, learned=True)
    obs = np.zeros((2, 4 + 3 * 8))
    obs[:, 4::3] = [1, 0, 1, 0, 1, 0, 1, 0]
    assert weights._relabel(obs) is obs
    weights.estimates[1] = [-1.0, 1.0]  # run 1 learned the swap
    seen = weights._relabel(obs)
    np.testing.assert_array_equal(seen[0], obs[0])
    np.testing.assert_array_equal(seen[1, 4::3], 1 - obs[1, 4::3])
    weights.tell_swap()
    np.testing.assert_array_equal(weights.estimates, [[-1.0, 1.0], [1.0, -1.0]])


@pytest.mark.slow
def test_a_learned_weights_run_is_the_given_one_until_a_kind_pays_otherwise():
    _, given = _run(_spec(), 500)
    _, learned = _run(_spec(weights="learned"), 500)
    np.testing.assert_array_equal(given.reward, learned.reward)


@pytest.mark.parametrize(
    "events, message",
    [
        ([{"step": 5, "remove": 23}], "no Shepherd of resolution 23"),
        ([{"step": 5, "priorities": [1.0]}], "priorities gives 1 numbers for 2 Shepherds"),
        ([{"step": 5, "add": 23}, {"step": 6, "red_weights": [0, 0]}], "red_weights gives 2"),
        ([{"step": 5, "remove": 3}, {"step": 6, "remove": 7}], "cannot remove the last"),
    ],
)
def test_events_that_cannot_apply_are_refused_before_the_run(events, message):
    spec = _spec(events=events)
    with pytest.raises(ValueError, match=message):
        check_plan(spec, agent_events(spec))


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"kind": "shepherd", "events": [{"step": 5, "add": 23}]}, "add needs kind multi"),
        ({"kind": "random", "events": [{"step": 5, "swap": True}]}, "takes no agent events"),
        ({"kind": "multi", "events": [{"step": 5, "priority": 1.0}]}, "one change"),
        ({"kind": "multi", "events": [{"step": 5, "swap": True, "silent": True}]}, "add only"),
        ({"kind": "multi", "events": [{"step": 5, "add": 23, "silent": 1}]}, "silent must be"),
        (
            {
                "kind": "multi",
                "events": [{"step": 5, "attention": {"value": 0, "box": [[0], [2]]}}],
            },
            "in [0, 1]",
        ),
    ],
)
def test_bad_agent_events_are_named(spec, message):
    with pytest.raises(EventError, match=message.replace("[", r"\[").replace("]", r"\]")):
        agent_events(spec)


def test_events_come_typed_and_keep_what_was_written():
    written = [
        {"step": 9, "attention": {"value": 0, "box": [[0, 0], [0.5, 1]]}},
        {"step": 8, "red_weights": [-1, 0], "green_weight": 2},
        {**ADD, "silent": True},
    ]
    weights, attention, add = agent_events({"kind": "multi", "events": written})  # by step
    assert add.change == Add(5, 1.0, -1.0, True) and add.label == "add N5 silent@400"
    assert weights.change == Weights(2.0, None, (-1.0, 0.0)) and weights.what == "weights"
    assert attention.change == Attention(0.0, (0.0, 0.0), (0.5, 1.0), None)
    # the record keeps the numbers as written (-1, not -1.0): the stored bytes
    assert add.detail() == '{"add":5,"priority":1.0,"red_weight":-1,"silent":true,"step":400}'
    assert weights.detail() == '{"green_weight":2,"red_weights":[-1,0],"step":8}'


SINGLE = ("experiment=single", "agent=multi_3_7_23", "steps=1000")


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["agent.events=[{step: 5, attention: {value: 0, box: [[0], [1]]}}]"],
            "attention.box's corners give 1 number(s); the game has 2 axes",
        ),
        (
            [
                "env.dims=3",
                "agent.events=[{step: 5, attention: {value: 0, box: [[0, 0], [1, 1]]}}]",
            ],
            "the game has 3 axes",
        ),
        (["agent.weights=learned", "agent.weight_rate=0"], "agent.weight_rate"),
        (["agent.weights=learned", "agent.weight_rate=1.5"], "must be in (0, 1], got 1.5"),
    ],
)
def test_events_and_weights_the_workers_would_refuse_are_refused_up_front(overrides, message):
    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError) as err:
        config(*SINGLE, *overrides)
    assert message in str(err.value)


def test_an_attention_box_of_the_games_axes_and_a_rate_in_range_pass():
    config(*SINGLE, "agent.events=[{step: 5, attention: {value: 0, box: [[0, 0], [1, 1]]}}]")
    config(*SINGLE, "agent.weights=learned", "agent.weight_rate=1")
    config(*SINGLE, "agent.weight_rate=2")  # read by learned weights only: given leaves it out


BOX = "box: [[0, 0], [1, 1]]"


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["agent.events=[{step: 5, swap: true}, {step: 5, swap: true}]"],
            "agent.events: two swaps at step 5 cancel each other",
        ),
        (
            ["env.events=[{step: 5, swap: true}, {step: 5, swap: true}]"],
            "env.events: two swaps at step 5 cancel each other",
        ),
        (
            ["agent.events=[{step: 5, attention: {value: 0, box: [[0.5, 0], [0.2, 1]]}}]"],
            "box must give lo <= hi on every axis",
        ),
        (
            [f"agent.events=[{{step: 5, attention: {{value: 0, {BOX}, resolution: 5}}}}]"],
            "attention.resolution 5 is no member at its step (members: [3, 7, 23])",
        ),
        (  # a silent Shepherd is no member before its step
            [
                f"agent.events=[{{step: 6, add: 5, silent: true}}, "
                f"{{step: 5, attention: {{value: 0, {BOX}, resolution: 5}}}}]"
            ],
            "attention.resolution 5 is no member",
        ),
        (["agent=random", "agent.weights=learned"], "kind random reads no goal kind weights"),
        (["agent=greedy", "agent.weights=learned"], "kind greedy reads no goal kind weights"),
    ],
)
def test_events_and_weights_that_would_do_nothing_are_refused(overrides, message):
    from shepherd.harness.schema import ConfigError

    with pytest.raises(ConfigError) as err:
        config(*SINGLE, *overrides)
    assert message in str(err.value)


def test_swaps_on_two_steps_and_attention_on_an_added_member_pass():
    config(*SINGLE, "agent.events=[{step: 5, swap: true}, {step: 6, swap: true}]")
    config(
        *SINGLE,
        f"agent.events=[{{step: 4, add: 5}}, {{step: 5, attention: {{value: 0, {BOX}, "
        "resolution: 5}}]",
    )
