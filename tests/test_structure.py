"""The house's layering: no import circle anywhere in the tree (imports inside functions
included), the foundation imports neither the co-simulation nor the FMU builds, the plant
FMU ships no figures."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("models", "cosim", "fmus")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The project modules ``path`` imports (absolute or relative, at any depth)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")
                up = up[: len(up) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in modules:
                t = t.rpartition(".")[0]
            if t and t != name:
                out.add(t)
    return out


def _graph() -> dict[str, set[str]]:
    files = [f for pkg in PACKAGES for f in (ROOT / pkg).rglob("*.py")]
    modules = {_module_name(f) for f in files}
    graph = {_module_name(f): _imports(f, modules) for f in files}
    # a package's __init__ importing its own modules is not a circle through the package
    return {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in graph.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_circle_in_the_tree():
    assert _cycle(_graph()) is None, " -> ".join(_cycle(_graph()))


def test_the_cycle_finder_finds_a_circle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_the_foundation_imports_neither_cosim_nor_fmus():
    bad = {m: sorted(d for d in deps if d.split(".")[0] in ("cosim", "fmus"))
           for m, deps in _graph().items() if m.startswith("models")}
    assert not any(bad.values()), bad


def test_the_plant_lives_in_its_own_package_and_figures_are_not_shipped():
    from fmus.plant.build import NOT_SHIPPED

    assert (ROOT / "models" / "plant" / "builder.py").exists()
    assert not (ROOT / "models" / "plant.py").exists()
    assert "figures" in NOT_SHIPPED
    plant = {m for m in _graph() if m.startswith("models.plant")}
    assert not any(d.startswith("models.figures") for m in plant for d in _graph()[m])


# cosim's subpackages in layers: a subpackage imports only those of a lower layer (and the
# foundation); the command line (cosim.__main__) sits on top of them all
COSIM_LAYERS = {"engine": 0, "handoff": 1, "analysis": 1, "study": 2, "report": 3}


def test_cosim_is_its_subpackages_and_each_imports_only_lower_layers():
    loose = sorted(p.name for p in (ROOT / "cosim").glob("*.py")
                   if p.name not in ("__init__.py", "__main__.py"))
    assert not loose, f"modules beside the subpackages: {loose}"
    assert {p.parent.name for p in (ROOT / "cosim").glob("*/__init__.py")} == set(COSIM_LAYERS)
    up = {}
    for m, deps in _graph().items():
        parts = m.split(".")
        if parts[0] != "cosim" or len(parts) < 3:
            continue
        for d in deps:
            sub = d.split(".")[1] if d.startswith("cosim.") else None
            if sub and sub != parts[1] and COSIM_LAYERS[sub] >= COSIM_LAYERS[parts[1]]:
                up.setdefault(m, []).append(d)
    assert not up, up


def test_the_fe_plates_online_parts_import_none_of_its_mesher_parts():
    """The plant and its FMU load the FE plate without netgen: the online modules of
    models.plant.plate_fe never import the offline ones (mesh, reduce, direct, cli)."""
    offline = {f"models.plant.plate_fe.{m}" for m in ("mesh", "reduce", "direct", "cli")}
    graph = _graph()
    online = {m for m in graph if m.startswith("models.plant.plate_fe") and m not in offline}
    assert "models.plant.plate_fe.body" in online
    bad = {m: sorted(graph[m] & offline) for m in online if graph[m] & offline}
    assert not bad, bad
