"""The layering of docs/architecture.md: a module imports only its own layer and those above it."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "highway_sumo"
LAYER = {"errors": 1, "files": 1, "interrupts": 1, "machine": 1, "config": 1, "seeds": 1, "sim": 2, "env": 3, "agents": 4, "rollout": 5,
         "training": 6, "evaluation": 7, "analysis": 8, "study": 9, "cli": 10,
         "__init__": 1}  # the package's own __init__: the foundation layer only (interrupts, first thing a worker does)


def _layer(module: str) -> int:
    return LAYER[module.split(".")[1]] if module.count(".") else LAYER["__init__"]


def test_no_import_runs_up_a_layer():
    upward = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        own = _layer(name) if name != "highway_sumo" else LAYER["__init__"]
        for node in ast.walk(ast.parse(path.read_text())):
            targets = [node.module] if isinstance(node, ast.ImportFrom) and node.module else \
                [a.name for a in node.names] if isinstance(node, ast.Import) else []
            for target in targets:
                if target.startswith("highway_sumo.") and _layer(target) > own:
                    upward.append(f"{name} imports {target}")
    assert not upward, upward


def test_the_simulation_strategies_do_not_import_the_simulation():
    """Traffic sources and ego drivers see the simulation through sim/view.py: no import circle."""
    importers = []
    for path in (PACKAGE / "sim").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module == "highway_sumo.sim.simulation":
                importers.append(path.name)
    assert importers == []


def _imports() -> dict[str, set[str]]:
    """Each module of the package -> the package's modules it imports, at its top or inside a function."""
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        modules[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = path
    graph = {}
    for name, path in modules.items():
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("highway_sumo"):
                targets |= {f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                            for a in node.names}
            elif isinstance(node, ast.Import):
                targets |= {a.name for a in node.names}
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def test_no_module_imports_itself_through_others():
    """No import circle, at any depth (a circle in one layer passes the test above)."""
    graph = _imports()
    circles = []
    for start in graph:  # a depth-first walk from each module, looking for a way back to it
        seen, todo = set(), list(graph[start])
        while todo:
            module = todo.pop()
            if module == start:
                circles.append(start)
                break
            if module not in seen:
                seen.add(module)
                todo += graph[module]
    assert circles == [], f"modules in an import circle: {circles}"


# private names of the libraries we drive that a module may reach (argparse's parsed actions, os._exit in a worker,
# libsumo's C functions)
LIBRARY_PRIVATES = {"_exit", "_actions", "_SubParsersAction", "_libsumo"}


def test_no_module_reads_another_modules_private_attributes():
    """``obj._name`` off ``self``/``cls`` only for a name the module itself defines (its own class's, reached
    through another instance): never another module's private state."""
    reads = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        own = {n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef))} | \
            {t.attr for n in ast.walk(tree) if isinstance(n, (ast.Assign, ast.AnnAssign))
             for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Attribute)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__") \
                    and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")) \
                    and node.attr not in own and node.attr not in LIBRARY_PRIVATES:
                reads.append(f"{path.relative_to(PACKAGE)}:{node.lineno} .{node.attr}")
    assert reads == [], reads
