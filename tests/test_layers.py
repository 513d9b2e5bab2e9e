"""The package's folders are its layers: no module imports a higher layer, and no two modules
import each other, however lazily (function-level imports count). Within the env layer the
two families of games (WaterWorld, the goal tasks) import nothing of each other."""

import ast
from pathlib import Path

import pytest
import shepherd.cli
import shepherd.conf

import shepherd

#: Layer of each top-level part of the package; a module may import its own layer or lower.
LAYERS = {
    "shepherd": 0,  # the root package: version and the gymnasium registration only
    "shepherd.checks": 0,
    "shepherd.conf": 0,
    "shepherd.env": 1,
    "shepherd.agents": 2,
    "shepherd.lifelong": 3,  # events change the game (env) and the agents mid-run
    "shepherd.harness": 4,
    "shepherd.report": 5,
    "shepherd.viz": 5,
    "shepherd.cli": 6,
}


#: The env layer's families, apart: a family's module imports its own family and the env
#: modules shared by both (the view, the action set), never the other family, nor the
#: `shepherd.env` package (it re-exports WaterWorld's names); a shared module imports
#: neither family.
FAMILIES = ("shepherd.env.waterworld", "shepherd.env.goal")


def modules() -> dict[str, Path]:
    """Every module of the package, the shipped cli/ and conf/ included, by dotted name."""
    roots = {
        "shepherd": Path(shepherd.__file__).parent,
        "shepherd.cli": Path(shepherd.cli.__file__).parent,
        "shepherd.conf": Path(shepherd.conf.__file__).parent,
    }
    found = {}
    for prefix, root in roots.items():
        for path in root.rglob("*.py"):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((prefix, *parts))] = path
    return found


def imports(path: Path, known: set[str]) -> set[str]:
    """The package modules `path` imports, anywhere in it."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # `from a.b import c` imports module a.b.c when there is one, else a name of a.b
            subs = [f"{node.module}.{a.name}" for a in node.names]
            names = [n if n in known else node.module for n in subs]
        else:
            continue
        found |= {n for n in names if n in known}
    return found


def part(module: str) -> str:
    """The LAYERS key a module belongs to (its longest matching prefix)."""
    return max((k for k in LAYERS if module == k or module.startswith(k + ".")), key=len)


MODULES = modules()
GRAPH = {m: imports(p, set(MODULES)) - {m} for m, p in MODULES.items()}


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_no_module_imports_a_higher_layer(module):
    mine = part(module)
    upward = [
        m
        for m in GRAPH[module]
        if m != "shepherd"
        and (
            LAYERS[part(m)] > LAYERS[mine]
            or (LAYERS[part(m)] == LAYERS[mine] != 0 and part(m) != mine)
        )
    ]
    assert not upward, f"{module} (layer {mine}) imports {upward}"


def family(module: str) -> str | None:
    """The FAMILIES entry an env module belongs to, None for a shared one."""
    return next((f for f in FAMILIES if module == f or module.startswith(f + ".")), None)


@pytest.mark.parametrize(
    "module", sorted(m for m in GRAPH if m.startswith("shepherd.env.") or m in FAMILIES)
)
def test_env_families_import_nothing_of_each_other(module):
    mine = family(module)
    env = [m for m in GRAPH[module] if m == "shepherd.env" or m.startswith("shepherd.env.")]
    crossing = [m for m in env if m == "shepherd.env" or family(m) not in (None, mine)]
    assert not crossing, f"{module} ({mine or 'shared by both families'}) imports {crossing}"


def test_no_import_cycles():
    def visit(module, path):
        for m in sorted(GRAPH[module]):
            if m in path:
                cycle = path[path.index(m) :] + [m]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if m not in done:
                visit(m, path + [m])
        done.add(module)

    done: set[str] = set()
    for module in sorted(GRAPH):
        if module not in done:
            visit(module, [module])


#: The names a config mapping goes by as a parameter (a composition's spec, the run's cfg).
#: env and agents read no config: they take numbers, `Rules`, a `GoalTask` or `DeepSettings`,
#: which the harness makes of one (docs/architecture.md).
CONFIG_NAMES = {"spec", "cfg", "config", "conf"}


def config_reads(path: Path) -> list[str]:
    """`function: read` for each parameter of CONFIG_NAMES a function of `path` reads as a
    mapping: subscripted, `.get` (or keys, values, items) called, or tested with `in`."""
    found = []
    for fn in ast.walk(ast.parse(path.read_text())):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        a = fn.args
        params = [*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg]
        names = {p.arg for p in params if p is not None} & CONFIG_NAMES
        for node in ast.walk(fn) if names else ():
            if isinstance(node, ast.Subscript):
                seen = node.value
            elif isinstance(node, ast.Attribute) and node.attr in (
                "get",
                "keys",
                "values",
                "items",
            ):
                seen = node.value
            elif isinstance(node, ast.Compare) and isinstance(node.ops[0], (ast.In, ast.NotIn)):
                seen = node.comparators[0]
            else:
                continue
            if isinstance(seen, ast.Name) and seen.id in names:
                found.append(f"{getattr(fn, 'name', 'lambda')}: {ast.unparse(node)}")
    return found


def test_config_reads_are_found():  # the check above would pass if it found none
    reads = config_reads(MODULES["shepherd.harness.kinds.deep"])
    assert "check_deep: spec['learning_rate']" in reads
    assert any(r.startswith("deep_settings: spec.get") for r in reads)
    assert any(" in spec" in r for r in reads)


def test_the_graph_is_read():  # the checks above would pass on an empty graph
    assert {"shepherd.harness.store", "shepherd.checks"} <= GRAPH["shepherd.harness.plan"] | set(
        GRAPH["shepherd.harness.store_layout"]
    )
    assert "shepherd.agents.shepherd" in GRAPH["shepherd.viz.watch"]
    assert len(GRAPH) > 40
    assert "shepherd.env.waterworld.rules" in GRAPH["shepherd.env.waterworld.board"]
    assert "shepherd.env.goal.vector" in GRAPH["shepherd.env.goal.pointmaze"]
    assert "shepherd.env.actions" in GRAPH["shepherd.env.goal.vector"]


def test_no_import_cycle_through_a_package():
    # `from shepherd.report import reach` runs shepherd/report/__init__.py and takes a name
    # from its namespace, so it imports the package as well as the module: GRAPH counts only
    # the module, and so missed report -> report.write -> report.reach_goals -> report (the
    # package re-exported write_report). Here `from P import n` is an edge to P and to P.n.
    # (A child's `from P.m import x` runs P's __init__ too, but takes nothing from it: a
    # package that imports its children, as shepherd.env does, is no cycle by that alone.)
    known = set(MODULES)

    def edges(path: Path) -> set[str]:
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
        return found & known

    graph = {m: edges(p) - {m} for m, p in MODULES.items()}
    assert "shepherd.harness.store" in graph["shepherd.report.reach_goals"]  # the graph is read
    done: set[str] = set()

    def visit(module: str, path: list[str]) -> None:
        for m in sorted(graph[module]):
            if m in path:
                cycle = path[path.index(m) :] + [m]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if m not in done:
                visit(m, path + [m])
        done.add(module)

    for module in sorted(graph):
        if module not in done:
            visit(module, [module])


def test_the_report_package_offers_its_functions():
    # shepherd/report/__init__.py loads two of them on first use; `load` is also the name of
    # a module, which once imported would shadow a lazy name
    import shepherd.report.write  # noqa: F401  (imports the module shepherd.report.load)
    from shepherd.report import load, natural_key, write_report

    assert all(callable(f) for f in (load, natural_key, write_report))


#: The names a config mapping goes by where one is read, and the keys of a config's
#: events and agent spec: a lifelong module reading either would be parsing a config, the
#: harness's job (`shepherd.harness.events` hands the lifelong layer typed `Event`s).
READ_NAMES = {"spec", "cfg", "config", "env", "item", "s"}
CONFIG_KEYS = {
    "events", "step", "swap", "num_creeps", "maze_map", "maze", "add", "remove", "priorities",
    "priority", "green_weight", "red_weight", "red_weights", "silent", "attention", "box",
    "value", "resolution", "resolutions", "kind", "weights", "weight_rate", "name",
}  # fmt: skip


def config_key_reads(path: Path) -> list[str]:
    """Where `path` subscripts or `.get`s a config-named mapping (or an `x.spec`), or any
    mapping by a config key: "line: source" each."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Subscript):
            mapping, key = node.value, node.slice
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            if node.func.attr != "get" or not node.args:
                continue
            mapping, key = node.func.value, node.args[0]
        else:
            continue
        named = (isinstance(mapping, ast.Name) and mapping.id in READ_NAMES) or (
            isinstance(mapping, ast.Attribute) and mapping.attr == "spec"
        )
        keyed = isinstance(key, ast.Constant) and key.value in CONFIG_KEYS
        if named or keyed:
            found.append((node.lineno, f"{node.lineno}: {ast.unparse(node)}"))
    return [line for _, line in sorted(found)]


BELOW_THE_HARNESS = ("shepherd.env", "shepherd.agents", "shepherd.lifelong")


@pytest.mark.parametrize("module", sorted(m for m in MODULES if part(m) in BELOW_THE_HARNESS))
def test_nothing_below_the_harness_reads_a_config(module):
    # docs/architecture.md: env, agents and lifelong take numbers, Rules, a GoalTask,
    # DeepSettings or typed Events, which the harness makes of a config
    reads = config_reads(MODULES[module]) + config_key_reads(MODULES[module])
    assert not reads, f"{module} reads a config mapping (make its settings in the harness): {reads}"


def test_a_config_read_is_seen(tmp_path):  # the check above would pass on a blind reader
    path = tmp_path / "m.py"
    path.write_text("def f(spec, e, d):\n    return spec.get('a'), e.spec['x'], d['add']\n")
    assert len(config_key_reads(path)) == 3
