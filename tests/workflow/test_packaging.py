"""Package metadata and the package outside the checkout (issue 12).

The full check -- a fresh virtual environment, ``pip install`` of a copy of the repository, and
``replicate point paper A 1.43`` from a directory holding only ``data/cases/`` -- is the CI stage
``.ci/check_install.sh`` (it downloads or reuses the dependency wheels), and only there: a run of
the point from the built package here repeated it (and compiled every kernel cold, the built
package's files being new to numba's cache). Here, without a network: the build step that ships
the data is run into a temporary directory and the package's data are read from there, with the
site machinery off so that the editable install of this checkout cannot be picked up instead.
The completeness of constraints.txt is the CI stage ``constraints complete``
(``.ci/check_constraints.py`` in the fresh environment); here only its failure messages.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import re
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import pytest

from replicate import config

REPO = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())


def _setup_module():
    spec = importlib.util.spec_from_file_location("replicate_setup", REPO / "setup.py")
    text = (REPO / "setup.py").read_text()
    tree = ast.parse(text)
    # the PACKAGED tuple, without running setup()
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "PACKAGED":
            return ast.literal_eval(node.value)
    raise AssertionError(f"{spec.origin}: no PACKAGED = (...) assignment")


def test_requires_python_matches_the_pins_and_the_readme():
    assert PYPROJECT["project"]["requires-python"] == ">=3.11"
    assert "Python >= 3.11" in (REPO / "README.md").read_text()
    assert "Python >= 3.10" not in (REPO / "README.md").read_text()


#: import name -> distribution name, where they differ
_DISTRIBUTION = {"yaml": "pyyaml"}


def _third_party_imports() -> set[str]:
    stdlib = set(sys.stdlib_module_names)
    names = set()
    for path in (REPO / "src" / "replicate").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return {n for n in names if n not in stdlib and n not in ("replicate", "__future__")}


def _names(requirements) -> dict[str, str]:
    out = {}
    for req in requirements:
        match = re.match(r"^([A-Za-z0-9._-]+)\s*(.*)$", req)
        out[re.sub(r"[-_.]+", "-", match.group(1)).lower()] = match.group(2)
    return out


def test_every_imported_distribution_is_declared_with_a_lower_bound():
    """`pip install .` must install what the package imports (it installed nothing before)."""
    runtime = _names(PYPROJECT["project"].get("dependencies", []))
    optional = {}
    for group in PYPROJECT["project"].get("optional-dependencies", {}).values():
        optional.update(_names(group))
    for module in sorted(_third_party_imports()):
        dist = _DISTRIBUTION.get(module, module)
        # snakemake is only imported by `check-report` (the workflow extra)
        declared = runtime if dist != "snakemake" else optional
        assert dist in declared, f"pyproject.toml: `{module}` is imported but `{dist}` is not declared"
    for dist, spec in {**runtime, **optional}.items():
        assert spec.startswith(">="), f"pyproject.toml: {dist} needs a lower bound (>=), got {spec!r}"


def test_lower_bounds_are_met_by_the_exact_pins():
    from packaging.requirements import Requirement

    pins = {}
    for line in (REPO / "requirements.txt").read_text().splitlines():
        if "==" in line and not line.startswith("#"):
            name, version = line.split("==")
            pins[re.sub(r"[-_.]+", "-", name).lower()] = version.strip()
    for text in PYPROJECT["project"]["dependencies"]:
        req = Requirement(text)
        name = re.sub(r"[-_.]+", "-", req.name).lower()
        assert name in pins, f"requirements.txt does not pin {name}"
        assert req.specifier.contains(pins[name]), f"{text} excludes the pinned {pins[name]}"


def test_py_typed_exists():
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["replicate"]
    assert (REPO / "src" / "replicate" / "py.typed").is_file()


def test_constraints_check_names_what_is_missing(tmp_path):
    constraints = (REPO / "constraints.txt").read_text()
    dropped = tmp_path / "constraints.txt"
    dropped.write_text(re.sub(r"^llvmlite==.*\n", "", constraints, flags=re.M))
    result = subprocess.run(
        [sys.executable, str(REPO / ".ci" / "check_constraints.py"), "--closure",
         "--constraints", str(dropped), "--requirements", str(REPO / "requirements.txt")],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 1
    assert "llvmlite==" in result.stdout and "installed but not pinned" in result.stdout
    unapplied = tmp_path / "requirements.txt"
    unapplied.write_text((REPO / "requirements.txt").read_text().replace("-c constraints.txt\n", ""))
    result = subprocess.run(
        [sys.executable, str(REPO / ".ci" / "check_constraints.py"), "--closure",
         "--requirements", str(unapplied)],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 1 and "does not apply the constraints" in result.stdout


# --------------------------------------------------------------------------------------------
# the data outside the checkout


def test_checkout_is_the_default_root():
    assert config.is_checkout(config.REPO_ROOT)
    assert config.workflow_root() == REPO


def test_no_checkout_and_no_packaged_data_stops_with_a_clear_message(tmp_path, monkeypatch):
    monkeypatch.setattr(config, "REPO_ROOT", tmp_path / "not-a-checkout")
    monkeypatch.setattr(config, "PACKAGED_ROOT", tmp_path / "no-data")
    with pytest.raises(config.ConfigError, match="neither a checkout of the repository nor an installed package"):
        config.workflow_root()


def test_packaged_files_cover_what_the_package_reads():
    packaged = _setup_module()
    assert set(packaged) == {"data/published", "workflow/schemas", "workflow/config.yaml"}
    manifest = (REPO / "MANIFEST.in").read_text()
    for rel in packaged:
        assert rel in manifest, f"MANIFEST.in does not ship {rel} in the sdist"


@pytest.fixture(scope="module")
def built_package(tmp_path_factory) -> Path:
    """The package as the wheel holds it: setup.py's build_py run into a temporary directory."""
    if importlib.util.find_spec("setuptools") is None:  # Python >= 3.12 venvs come without it
        pytest.fail("setuptools is not installed in this environment; requirements.txt pins it "
                    "(pip install -r requirements.txt)")
    lib = tmp_path_factory.mktemp("lib")
    result = subprocess.run(
        [sys.executable, "setup.py", "-q", "build_py", "--build-lib", str(lib)],
        cwd=REPO, capture_output=True, text=True, timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    # setup.py's build leaves build/ metadata; the wheel build would too (git-ignored)
    return lib


def _run_outside(lib: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python -S`` with only the built package and this environment's dependencies on the path:
    no .pth file runs, so the editable install of the checkout is invisible."""
    site = sysconfig.get_paths()["purelib"]
    platsite = sysconfig.get_paths()["platlib"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(lib), site, platsite]), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-S", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)


def test_built_package_finds_its_data_outside_the_checkout(built_package, tmp_path):
    probe = _run_outside(built_package, tmp_path, "-c", (
        "import replicate.config as c, replicate.claims as k, replicate.backlash as b, "
        "replicate.reference_systems as r\n"
        "print(c.__file__); print(c.workflow_root())\n"
        "k.load_claims(); b.read_table1(); b.read_adopted_polynomial(); r.published_reference('lorenz')\n"
        "c.load_schema('case'); c.load_schema('config'); c.load_published_parameters()\n"
    ))
    assert probe.returncode == 0, probe.stderr
    module, root = probe.stdout.split()
    assert module.startswith(str(built_package))
    assert Path(root) == built_package / "replicate" / "_data"


#: an absolute path into a development machine's work or home directories
_MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|home|Users|root)/[\w.-]+")


def test_no_path_of_the_development_machine_in_tracked_files():
    """Instructions and scripts use the active environment (or the one .ci/run creates), never a
    path that exists only on the machine the project was written on."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, timeout=60)
    if listed.returncode != 0:
        pytest.skip("not a git checkout: no list of tracked files")
    hits = []
    for name in listed.stdout.decode().split("\0"):
        path = REPO / name
        if not name or not path.is_file() or path.suffix in (".parquet", ".png", ".pdf"):
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if _MACHINE_PATH.search(line):
                hits.append(f"{name}:{number}: {line.strip()}")
    assert not hits, "development-machine paths:\n" + "\n".join(hits)
