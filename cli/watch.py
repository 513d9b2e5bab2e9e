"""`shepherd-watch`: watch a Shepherd learn live, its Q-fields as heat maps, or record it."""

from __future__ import annotations

import argparse
import os
import sys

from shepherd.conf import CONF_DIR

from shepherd.harness.checks import check_agent
from shepherd.harness.compose import composition_name
from shepherd.harness.factory import make_agent, make_env
from shepherd.harness.schema import MAX_SEED, AgentConfig, ConfigError, EnvConfig
from shepherd.viz.video import RECORD_FORMATS, VideoError

WATCHABLE = ("shepherd", "multi")


def _positive(kind, least=1e-300, what="a positive number"):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not least <= value < float("inf"):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")
        return value

    return parse


def _seed(text: str) -> int:
    value = _positive(int, 0, f"an integer from 0 to {MAX_SEED}")(text)
    if value > MAX_SEED:  # the game's RandomState takes no more (shepherd.harness.schema.MAX_SEED)
        raise argparse.ArgumentTypeError(f"must be an integer from 0 to {MAX_SEED}, got {text!r}")
    return value


def _parser() -> argparse.ArgumentParser:
    agents = sorted(p.stem for p in (CONF_DIR / "agent").glob("*.yaml"))
    parser = argparse.ArgumentParser(
        prog="shepherd-watch",
        description="Watch a Shepherd or Multi-Shepherd learn WaterWorld: the board, then each "
        "Shepherd's Q-field (max over actions, per player cell) as a heat map with "
        "its grid, like the paper's Fig. 2. Opens a window, or with --record writes "
        "a video headless.",
    )
    parser.add_argument(
        "--agent",
        default="multi_3_7_23",
        help=f"agent config from conf/agent/ ({', '.join(agents)}); default multi_3_7_23",
    )
    parser.add_argument(
        "--resolutions",
        type=_positive(int),
        nargs="+",
        metavar="N",
        help="override the resolutions: one N for a Shepherd, several for a Multi-Shepherd",
    )
    parser.add_argument(
        "--set",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="override agent config keys, e.g. --set alpha=0.3 velocity_bins=3",
    )
    parser.add_argument(
        "--seed", type=_seed, default=0, help="the run's seed (the same run as shepherd-run's seed)"
    )
    parser.add_argument("--steps", type=_positive(int), default=20_000, help="learning steps")
    parser.add_argument(
        "--every",
        type=_positive(int),
        default=20,
        help="draw a frame every k learning steps (default 20)",
    )
    parser.add_argument(
        "--fps",
        type=_positive(float),
        default=30.0,
        help="frames per second shown (and of a recording)",
    )
    parser.add_argument("--scale", type=_positive(int), default=6, help="pixels per board px")
    parser.add_argument("--creeps", type=_positive(int), default=8, help="creeps on the board")
    parser.add_argument(
        "--record",
        metavar="PATH",
        help=f"write a video instead of opening a window "
        f"({' or '.join(RECORD_FORMATS)}; .mp4 needs the video extra; "
        f"a GIF is kept in memory until the end, about W x H bytes "
        f"a frame, so use .mp4 for long runs)",
    )
    return parser


def agent_spec(name: str, resolutions, overrides: list[str]) -> dict:
    """The composition spec of conf/agent/<name>.yaml with the command line's overrides."""
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    path = CONF_DIR / "agent" / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in path.parent.glob("*.yaml")))
        raise ConfigError(f"--agent must be one of {known}; got {name!r}")
    try:
        cfg = OmegaConf.merge(
            OmegaConf.structured(AgentConfig),
            OmegaConf.load(path),
            OmegaConf.from_dotlist(overrides),
        )
        if resolutions:
            cfg.resolutions = list(resolutions)
            if cfg.kind in WATCHABLE:
                cfg.kind = "shepherd" if len(resolutions) == 1 else "multi"
            for key in ("priorities", "red_weights"):  # per resolution: the config's were
                given = any(o.startswith(f"{key}=") for o in overrides)  # for others
                if (
                    not given
                    and cfg[key] is not None
                    and (len(cfg[key]) != len(resolutions) or cfg.kind != "multi")
                ):
                    cfg[key] = None
    except OmegaConfBaseException as err:
        raise ConfigError(f"--set {' '.join(overrides)}: {str(err).splitlines()[0]}") from None
    spec = OmegaConf.to_container(cfg)
    if spec["kind"] not in WATCHABLE:
        raise ConfigError(
            f"only Shepherds have Q-fields to show: the agent's kind must be one "
            f"of {', '.join(WATCHABLE)}; {name} is {spec['kind']!r}"
        )
    spec["name"] = composition_name(spec)
    check_agent(spec)
    return spec


def _sink(args, palette):
    if args.record is None:
        from shepherd.viz.video import Window

        return Window(args.fps)
    from shepherd.viz.video import open_recorder

    return open_recorder(args.record, args.fps, palette)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.record is not None:  # headless: no window, even where a display exists
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    try:
        spec = agent_spec(args.agent, args.resolutions, args.set)
        env_cfg = {**vars(EnvConfig()), "num_creeps": args.creeps}
        env = make_env(env_cfg, 1)
        from shepherd.viz.watch import PALETTE, FieldView, watch_run

        sink = _sink(args, PALETTE)  # before the agent: a bad path fails fast
        agent = make_agent(spec, env.rules, [args.seed])
        view = FieldView(agent, env.rules, args.scale)
    except (ConfigError, VideoError) as err:
        print(f"shepherd-watch: error: {err}", file=sys.stderr)
        return 2

    def show(obs, t, totals):
        return sink.write(
            view.frame(obs), f"{spec['name']} step {t:,} reward {totals['reward']:+.0f}"
        )

    print(
        f"{spec['name']} ({agent.num_ids:,} Ids), seed {args.seed}, {args.steps:,} steps, "
        f"a frame every {args.every}" + (f" -> {args.record}" if args.record else "")
    )
    try:
        totals = watch_run(agent, env, args.seed, args.steps, args.every, show)
    except KeyboardInterrupt:
        totals = None
    finally:
        sink.close()
    if totals is None:
        print("interrupted", file=sys.stderr)
        return 130
    print(
        f"{totals['steps']:,} steps, {totals['frames']:,} frames: reward "
        f"{totals['reward']:+.0f} ({totals['green']} green, {totals['red']} red, "
        f"{totals['resets']} boards won)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
