"""The house's layering: no import circle anywhere in the tree (imports inside functions
included), the foundation imports neither the co-simulation nor the FMU builds, the controller
package sits between the FMU tooling and the build of all FMUs, the plant FMU ships no figures;
and the layout: the card's top-level folders only, each C FMU in one folder with its build."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("models", "cosim", "fmus", "controller")
#: the card's top level plus docs/ and bench/ (and the checkout's own: build/, dotfiles)
TOP_LEVEL = {"models", "fmus", "cosim", "controller", "tests", "results", "docs", "bench"}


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


def test_the_controller_builds_on_the_fmu_tooling_and_only_the_fmu_builds_import_it():
    """models < fmus' tooling (cmodel, buildtools) < controller < fmus.build (all FMUs) < cosim:
    the controller FMU is one package, built by the machinery every C model shares."""
    graph = _graph()
    tooling = {"fmus", "fmus.cmodel", "fmus.buildtools"}
    up = {m: sorted(d for d in deps if d.split(".")[0] not in ("models", "controller")
                    and d not in tooling)
          for m, deps in graph.items() if m.startswith("controller")}
    assert not any(up.values()), up
    users = {m for m, deps in graph.items() if m.startswith("fmus")
             and any(d.startswith("controller") for d in deps)}
    assert users <= {"fmus.build", "fmus.__main__"}, users
    assert not {"fmus.build", "fmus.__main__"} & {*graph["fmus.cmodel"], *graph["fmus.buildtools"]}


def _tracked() -> list[str]:
    """The repository's files and the new ones not ignored (not build/, the venv, egg-info)."""
    cmd = ["git", "ls-files", "--cached", "--others", "--exclude-standard"]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()


def test_top_level_folders_are_the_cards():
    folders = {f.split("/")[0] for f in _tracked() if "/" in f and not f.startswith(".")}
    assert folders <= TOP_LEVEL, sorted(folders - TOP_LEVEL)


@pytest.mark.parametrize("folder", ["controller", "fmus/trajectory", "fmus/multirate"])
def test_each_c_fmu_is_one_folder_with_its_c_and_its_build(folder):
    here = ROOT / folder
    assert (here / "build.py").exists() and list(here.glob("*.c")), folder
    if (here / "config.h").exists():  # a model on the glue: its one variable table beside it
        assert (here / "variables.py").exists()


def test_the_glue_is_one_folder_and_defines_the_models_logging_once():
    glue = ROOT / "fmus" / "cglue"
    assert (glue / "model.h").exists() and (glue / "fmi" / "fmi2Functions.h").exists()
    c_files = [ROOT / f for f in _tracked() if f.endswith(".c")]
    for fn in ("model_log", "model_variable_name", "model_unexpected", "model_refuse",
               "model_locked", "model_not_settable"):
        defining = [f.relative_to(ROOT).as_posix() for f in c_files
                    if re.search(rf"^\S.*\b{fn}\([^;]*\)\s*{{", f.read_text(), re.M)]
        assert defining == ["fmus/cglue/cosimulation.c"], (fn, defining)


def test_no_unused_module():
    """Every module is imported by the project, its tests or its benchmarks, or is a command
    (``__main__``), a slave script the plant FMU loads by path or an empty ``__init__.py`` (a
    folder of data files that ships as package data)."""
    from fmus.plant.build import FLAVOURS
    from fmus.plant.standalone.build import SERVER

    sources = [f for pkg in PACKAGES for f in (ROOT / pkg).rglob("*.py")]
    modules = set(_graph())
    users = [*sources, *(ROOT / "tests").glob("*.py"), *(ROOT / "bench").glob("*.py")]
    imported = set().union(*(_imports(f, modules) for f in users))
    scripts = {_module_name(f.script) for f in FLAVOURS.values()} | {_module_name(SERVER)}
    scripts |= {_module_name(f) for f in sources if f.name == "__init__.py"
                and not f.read_text().strip()}
    unused = sorted(m for m in modules - scripts if "." in m and not m.endswith("__main__")
                    and not any(i == m or i.startswith(m + ".") for i in imported))
    assert not unused, unused


def test_bench_imports_only_the_project():
    edits = [f.name for f in (ROOT / "bench").glob("*.py") if "sys.path" in f.read_text()]
    assert not edits, edits


@pytest.mark.parametrize("helper", ["python_host_env", "fmi_sim", "ecos"])
def test_the_host_helpers_have_one_home(helper):
    files = [ROOT / f for f in _tracked() if f.endswith(".py")]
    homes = [f.relative_to(ROOT).as_posix() for f in files
             if re.search(rf"^\s*def _?{helper}\(", f.read_text(), re.M)]
    assert homes == ["fmus/hosts.py"], homes


def test_one_fmu_slave_class_instantiates_fmus_for_the_project():
    """fmpy's FMU2Slave / FMU3Slave are opened in fmus/slave.py only (the master, the bench
    and the tests use its FMUSlave; a test may still call fmpy directly as a host)."""
    files = [f for f in _tracked() if f.endswith(".py") and f.split("/")[0] in
             (*PACKAGES, "bench")]
    users = [f for f in files if re.search(r"FMU[23]Slave\(", (ROOT / f).read_text())]
    assert users == ["fmus/slave.py"], users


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
