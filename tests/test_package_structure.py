"""The package's house rules, read from its source: sizes, imports, layers, errors.

Each file at most 400 lines; no function-level import of a ``qp_psdapf`` module (they
hide cycles); no import of a private name from another module; imports go one way
through the layers of ``docs/architecture.md``; every exception the package raises
on purpose derives from :class:`~qp_psdapf.QpPsdapfError`.
"""

from __future__ import annotations

import ast
import builtins
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "qp_psdapf"
MAX_LINES = 400

#: The layer of each top-level package or module: imports go to the same or a lower one.
LAYERS = {
    "core": 0,
    "fields": 1,
    "robot": 2,
    "human": 2,
    "planners": 3,
    "qp": 3,
    "safety": 4,
    "sim": 5,
    "analysis": 6,
    "benchmark": 7,
    "cli": 8,
}
# Top-level modules, by the layer they belong to.
LAYERS |= {"speed_step": 1}

BUILTIN_ERRORS = {
    name
    for name, value in vars(builtins).items()
    if isinstance(value, type) and issubclass(value, BaseException)
}


def _sources() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _module(path: Path) -> list[str]:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _target(path: Path, node: ast.ImportFrom) -> list[str]:
    """The absolute module an ``import from`` names, as parts."""
    if not node.level:
        return (node.module or "").split(".")
    here = _module(path)
    package = here if path.name == "__init__.py" else here[:-1]
    base = package[: len(package) - (node.level - 1)]
    return base + (node.module.split(".") if node.module else [])


def _trees() -> list[tuple[Path, ast.Module]]:
    return [(p, ast.parse(p.read_text(encoding="utf-8"))) for p in _sources()]


def test_no_file_is_over_400_lines() -> None:
    long = {
        str(p.relative_to(PACKAGE)): n
        for p in _sources()
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert not long, f"files over {MAX_LINES} lines: {long}"


def test_no_function_level_import_of_the_package() -> None:
    found = []
    for path, tree in _trees():
        for function in ast.walk(tree):
            if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for node in ast.walk(function):
                relative = (
                    isinstance(node, ast.ImportFrom) and _target(path, node)[0] == "qp_psdapf"
                )
                absolute = isinstance(node, ast.Import) and any(
                    a.name.split(".")[0] == "qp_psdapf" for a in node.names
                )
                if relative or absolute:
                    found.append(f"{path.relative_to(PACKAGE)}:{node.lineno} ({function.name})")
    # (The package root loads its heavy submodules lazily, by name: import_module.)
    assert not found, f"function-level imports: {found}"


def test_no_private_name_is_imported_from_another_module() -> None:
    found = [
        f"{path.relative_to(PACKAGE)}:{node.lineno} {alias.name}"
        for path, tree in _trees()
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and _target(path, node)[0] == "qp_psdapf"
        for alias in node.names
        if alias.name.startswith("_") and not alias.name.startswith("__")
    ]
    assert not found, f"private imports: {found}"


def test_imports_go_one_way_through_the_layers() -> None:
    found = []
    for path, tree in _trees():
        here = _module(path)
        if len(here) < 2 or here[1] not in LAYERS:
            continue  # the package root and __main__
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom):
                continue
            target = _target(path, node)
            # ``from .. import metrics``: the names imported are the modules.
            targets = [[*target, a.name] for a in node.names] if len(target) < 2 else [target]
            for t in targets:
                if t[0] == "qp_psdapf" and t[1] in LAYERS and LAYERS[t[1]] > LAYERS[here[1]]:
                    found.append(f"{'.'.join(here)} imports {'.'.join(t)}")
    assert not found, "imports against the layers:\n" + "\n".join(found)


def _protocol_raises(tree: ast.Module) -> set[int]:
    """Lines where Python's protocols demand a builtin: a module's ``__getattr__``."""
    return {
        node.lineno
        for function in ast.walk(tree)
        if isinstance(function, ast.FunctionDef) and function.name == "__getattr__"
        for node in ast.walk(function)
        if isinstance(node, ast.Raise)
    }


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_every_error_raised_derives_from_the_root(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    protocol = _protocol_raises(tree)
    raised = [
        f"{node.lineno}: {node.exc.func.id}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Raise)
        and isinstance(node.exc, ast.Call)
        and isinstance(node.exc.func, ast.Name)
        and node.exc.func.id in BUILTIN_ERRORS
        and node.lineno not in protocol
    ]
    assert not raised, f"builtin exceptions raised (use a QpPsdapfError subclass): {raised}"


def test_the_package_root_shows_its_public_names_only() -> None:
    import qp_psdapf

    assert dir(qp_psdapf) == sorted(qp_psdapf.__all__)
    assert not {"Any", "TYPE_CHECKING", "annotations"} & set(dir(qp_psdapf))
