"""The on-disk cache keys of the 2-state kernels cover what the kernels compile, and no more.

A 2-state kernel inlines the model functions it is closed over and whatever they call; its cache
entry is keyed by a digest of the source files of the package that defines them
(:func:`replicate.ode.two_state._stable_cells`) besides the engine's files. That is sound only if
what a model function can call lies in that package or in the engine: checked here from the
physics package's imports. And it is narrower than the whole ``replicate`` package, so editing
the analysis code does not recompile the kernels.
"""

from __future__ import annotations

import ast
from pathlib import Path

import replicate
from replicate.ode import two_state
from replicate.physics import model
from replicate.physics.case_loading import load_case

PACKAGE = Path(replicate.__file__).resolve().parent
#: what the physics package may import of ``replicate`` with compiled code in it: itself, the
#: engine (its files are in every kernel's dependency digest) and the numba flags (idem)
ALLOWED = ("replicate.physics", "replicate.ode", "replicate._numba")


def _replicate_imports(path: Path) -> set[str]:
    """The ``replicate`` modules ``path`` imports, relative imports resolved."""
    package = ".".join(("replicate", *path.resolve().parent.relative_to(PACKAGE).parts))
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
            names = [f"{base}.{node.module}" if node.module else base]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found.update(n for n in names if n == "replicate" or n.startswith("replicate."))
    return found


def _module_file(name: str) -> Path:
    path = PACKAGE.parent.joinpath(*name.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def test_what_physics_imports_from_elsewhere_in_the_package_has_no_compiled_code():
    """A model function can only call compiled code, so a Python helper imported from another
    part of the package (a path, a settings reader) cannot change a kernel."""
    for path in sorted((PACKAGE / "physics").rglob("*.py")):
        for name in _replicate_imports(path):
            if name.startswith(ALLOWED):
                continue
            source = _module_file(name).read_text()
            assert "jit" not in source and "numba" not in source, (
                f"{path.name} imports {name}, which has compiled code: the 2-state kernels' cache "
                f"key (two_state._cell_sources) must cover its package")


def test_a_mesh_kernel_is_keyed_by_the_physics_files_only(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml")
    mesh = model.mesh_field_from(model.gear_model(case, "A", 1.0))
    names, paths = two_state._cell_sources((mesh.rhs, mesh.jac, mesh.events, mesh.observables))
    assert all(name.startswith(("replicate.physics.", "replicate.ode.")) for name in names), names
    physics = {str(p) for p in (PACKAGE / "physics").rglob("*.py")}
    engine = {str(p) for p in (PACKAGE / "ode").rglob("*.py")}
    assert physics <= set(paths) <= physics | engine
    assert not any("/analysis/" in p or "/results/" in p for p in paths)
