"""The dependency direction of DESIGN.md, checked on the source: the pipeline is pure."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PIPELINE = ROOT / "pipeline"
FORBIDDEN_IN_PIPELINE = {"fastapi", "starlette", "sqlite3", "viser", "backend", "uvicorn"}
# Codec and file-format libraries belong to pipeline/io (synth writes through it too); XML to
# ELAN's formats (the document, and the time series it links).
ELAN_FORMATS = ("pipeline/io/eaf.py", "pipeline/io/timeseries.py")
IO_ONLY = {"av": ("pipeline/io",), "lxml": ELAN_FORMATS, "pympi": ("pipeline/io/eaf.py",)}


def imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def test_the_pipeline_imports_no_web_database_or_backend() -> None:
    offenders = {
        str(p.relative_to(ROOT)): sorted(imports(p) & FORBIDDEN_IN_PIPELINE) for p in PIPELINE.rglob("*.py")
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_codecs_and_file_formats_stay_in_pipeline_io() -> None:
    wrong = []
    for path in PIPELINE.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        for module in imports(path) & set(IO_ONLY):
            if not rel.startswith(IO_ONLY[module]):
                wrong.append(f"{rel} imports {module}")
    assert wrong == []


#: The pure rooms of the pipeline, lowest first: each may import only from itself and the
#: rooms before it, and none reads a file, starts a process, reads a clock or sleeps.
PURE_ROOMS = ("method", "cues", "flight", "analysis")
NOT_IN_PURE = {"time", "os", "pathlib", "subprocess", "multiprocessing", "shutil", "tempfile", "socket",
               "asyncio", "io", "glob"}  # fmt: skip


def calls(path: Path) -> set[str]:
    """The names called in a file: ``open(...)`` as ``open``, ``x.sleep(...)`` as ``sleep``."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            func = node.func
            found.add(
                func.id
                if isinstance(func, ast.Name)
                else func.attr
                if isinstance(func, ast.Attribute)
                else ""
            )
    return found


def room_files(room: str) -> list[Path]:
    files = sorted((PIPELINE / room).glob("**/*.py"))
    assert files, f"pipeline/{room}/ has no modules"
    return files


def test_the_pure_rooms_read_no_file_start_no_process_and_read_no_clock() -> None:
    wrong = []
    for room in PURE_ROOMS:
        for path in room_files(room):
            rel = path.relative_to(ROOT).as_posix()
            wrong += [f"{rel} imports {m}" for m in sorted(imports(path) & NOT_IN_PURE)]
            wrong += [f"{rel} calls {c}" for c in sorted(calls(path) & {"open", "print", "input", "sleep"})]
    assert wrong == []


def test_each_pure_room_imports_only_itself_and_the_rooms_below_it() -> None:
    wrong = []
    for level, room in enumerate(PURE_ROOMS):
        allowed = {f"pipeline.{r}" for r in PURE_ROOMS[: level + 1]}
        for path in room_files(room):
            for module in pipeline_imports(path):
                if ".".join(module.split(".")[:2]) not in allowed:
                    wrong.append(f"{path.relative_to(ROOT).as_posix()} imports {module}")
    assert wrong == []


SQL_CALLS = {"execute", "executemany", "executescript"}


def test_sql_runs_only_in_the_database_and_store_rooms() -> None:
    """``sqlite3`` is imported, and statements executed, in ``backend/db/`` and ``backend/store/``."""
    sql_rooms = ("backend/db/", "backend/store/")
    wrong = []
    for path in sorted((ROOT / "backend").glob("**/*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith(sql_rooms):
            continue
        if "sqlite3" in imports(path):
            wrong.append(f"{rel} imports sqlite3")
        wrong += [
            f"{rel} calls {c}" for c in sorted(calls(path) & {"execute", "executemany", "executescript"})
        ]
    assert wrong == []
    assert any(
        "sqlite3" in imports(p) for p in (ROOT / "backend" / "store").glob("*.py")
    )  # the rule still bites


def test_every_public_pipeline_function_has_a_docstring() -> None:
    missing = []
    for path in PIPELINE.rglob("*.py"):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            public = isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_")
            if public and ast.get_docstring(node) is None:
                missing.append(f"{path.relative_to(ROOT)}:{node.name}")
    assert missing == []


def test_the_3d_scene_is_described_without_viser() -> None:
    """Scenes are built by pure functions (backend/view3d/scene.py); only the adapter talks to viser."""
    assert (
        imports(ROOT / "backend" / "view3d" / "scene.py") & {"viser", "fastapi", "starlette", "sqlite3"}
        == set()
    )
    users = sorted(
        str(p.relative_to(ROOT)) for p in (ROOT / "backend").rglob("*.py") if "viser" in imports(p)
    )
    assert users == ["backend/view3d/adapter.py"]  # the adapter is the only place viser is used


def pipeline_imports(path: Path) -> list[str]:
    """The pipeline modules a file imports, by their full dotted names."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "pipeline":
            found.append(node.module)
        elif isinstance(node, ast.Import):
            found.extend(a.name for a in node.names if a.name.split(".")[0] == "pipeline")
    return found


def test_the_backend_uses_the_pipeline_through_its_public_names() -> None:
    # The command line (`pipeline.cli`, a package the server's commands extend) and everything
    # else from `pipeline`'s __all__, so the pipeline's modules can move.
    wrong = [
        f"{p.relative_to(ROOT)} imports {module}"
        for p in (ROOT / "backend").rglob("*.py")
        for module in pipeline_imports(p)
        if module not in ("pipeline", "pipeline.cli")
    ]
    assert wrong == []
    import pipeline

    assert all(hasattr(pipeline, name) for name in pipeline.__all__)
    assert len(set(pipeline.__all__)) == len(pipeline.__all__)


def module_graph() -> dict[str, set[str]]:
    """Every project module and the project modules it imports at its top level."""
    graph: dict[str, set[str]] = {}
    for package in ("pipeline", "backend"):
        for path in (ROOT / package).rglob("*.py"):
            rel = path.relative_to(ROOT).with_suffix("")
            name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
            found: set[str] = set()
            for node in ast.parse(path.read_text(encoding="utf-8")).body:  # top level: what runs at import
                if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                    found.add(node.module)
                elif isinstance(node, ast.Import):
                    found.update(a.name for a in node.names)
            graph[name] = {m for m in found if m.split(".")[0] in ("pipeline", "backend")}
    return graph


def test_no_import_cycles() -> None:
    graph = module_graph()
    # A package's __init__ re-exporting its modules is not a cycle: `pipeline` imports its
    # modules, which may import the version or names from each other, never the package back.
    edges = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node: str, path: list[str]) -> bool:
        state[node] = 1
        for dep in sorted(edges[node]):
            if dep == "pipeline" and node.startswith("pipeline."):
                continue  # `from pipeline import __version__`: the package is importing already
            if state.get(dep) == 1:
                cycle.extend([*path, node, dep])
                return True
            if state.get(dep) is None and visit(dep, [*path, node]):
                return True
        state[node] = 2
        return False

    for module in sorted(edges):
        if state.get(module) is None and visit(module, []):
            break
    assert cycle == []
