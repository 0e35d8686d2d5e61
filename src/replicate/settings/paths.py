"""Where the workflow's files are: this checkout, or the installed package's copy of its data;
and which files are the workflow's outputs (everything under ``results/``)."""

from __future__ import annotations

from pathlib import Path

from replicate.settings.errors import ConfigError

_THIS_FILE = Path(__file__).resolve()
_PACKAGE = _THIS_FILE.parents[1]
#: Repository root when the package runs from a checkout (``src/replicate/settings/paths.py`` ->
#: four levels up; an editable install). In an installed copy this path means nothing: use
#: :func:`workflow_root`. Functions take a ``root`` so that a copy of the workflow elsewhere uses
#: its own files.
REPO_ROOT = _THIS_FILE.parents[3]
#: An installed (non-editable) package carries a copy of the files it reads -- ``data/published/``,
#: ``workflow/schemas/`` and ``workflow/config.yaml`` -- under ``replicate/_data/`` with the same
#: layout, copied from the checkout when the wheel is built (``setup.py``); the checkout's files
#: stay the one source.
PACKAGED_ROOT = _PACKAGE / "_data"


def is_checkout(root: Path = REPO_ROOT) -> bool:
    """Whether ``root`` is the repository this package runs from (its ``src/replicate``)."""
    here = root / "src" / "replicate" / "settings" / "paths.py"
    return here.is_file() and here.resolve() == _THIS_FILE and (root / "workflow" / "schemas").is_dir()


def default_root() -> Path:
    """The checkout this package runs from, else the package's own copy of its data.

    Raises :class:`ConfigError` if neither exists (a package built without its data, e.g. by a
    tool that skipped ``setup.py``'s build step), instead of reading files from a wrong place.
    """
    if is_checkout(REPO_ROOT):
        return REPO_ROOT
    if (PACKAGED_ROOT / "workflow" / "schemas").is_dir() and (PACKAGED_ROOT / "data" / "published").is_dir():
        return PACKAGED_ROOT
    raise ConfigError(
        f"the replicate package at {_PACKAGE} is neither a checkout of the repository "
        f"nor an installed package with its data ({PACKAGED_ROOT} is missing); install it with "
        "`pip install .` (or `pip install -e .`) from the repository, whose build copies "
        "data/published/ and workflow/schemas/ into the package"
    )


def workflow_root(root: str | Path | None = None) -> Path:
    """The workflow directory holding ``data/`` and ``workflow/``: ``root``, or by default this
    checkout (editable install) or the installed package's copy (:func:`default_root`)."""
    return Path(root).resolve() if root is not None else default_root()



def rebuild_hint(path: str | Path) -> str:
    """How to replace a damaged file: rebuild it if it is an intermediate, else restore it."""
    path = Path(path)
    # Every intermediate lives under results/; anything else is an input of the workflow.
    if "results" in path.parts:
        return (
            "it is an output of this workflow, damaged after it was written (writes are "
            "atomic and verified: e.g. a full disk, an aborted copy or an edit); rebuild it and "
            f"what depends on it with `snakemake <targets> --forcerun {path}`, or delete it and "
            "rerun"
        )
    return "it is an input of the workflow: restore it (e.g. `git checkout -- <file>`)"


def kernel_cache_dir(cache_dir: str | Path, py_file: str | Path) -> Path | None:
    """Where the package's compiled kernels of the source file ``py_file`` are cached inside the
    kernel cache directory ``cache_dir`` (``NUMBA_CACHE_DIR``): under the file's path inside the
    package and a digest of its contents (``replicate.ode.cache.PackageCacheLocator``, and the
    workflow's check for a cold cache, ``replicate.study.kernels.cold``); None for a file
    outside the directory that holds the package."""
    import hashlib

    source = Path(py_file).resolve()
    try:
        inside = source.relative_to(_PACKAGE.parent)
    except ValueError:
        return None
    digest = hashlib.sha256(source.read_bytes()).hexdigest()[:16]
    return Path(cache_dir, *inside.parent.parts, f"{inside.stem}_{digest}")
