"""Package metadata and the package outside the checkout (issue 12).

The full check -- a fresh virtual environment, ``pip install`` of a copy of the repository, and
``replicate point paper A 1.43`` from a directory holding only ``data/cases/`` -- is the CI stage
``.ci/check_install.sh`` (it downloads or reuses the dependency wheels), and only there: a run of
the point from the built package here repeated it (and compiled every kernel cold, the built
package's files being new to numba's cache). Here, without a network: the wheel is built as
``pip install`` builds it, from a copy of what that stage copies, but with this environment's
setuptools (pinned in requirements.txt) instead of an isolated build environment; its metadata
are read, and the package imported from the unpacked wheel, with the site machinery off so that
the editable install of this checkout cannot be picked up instead. The completeness of
constraints.txt is the CI stage ``constraints complete`` (``.ci/check_constraints.py`` in the
fresh environment); here only its failure messages.
"""

from __future__ import annotations

import ast
import email.parser
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

from replicate.settings import paths
from replicate.settings.errors import ConfigError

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
    assert paths.is_checkout(paths.REPO_ROOT)
    assert paths.workflow_root() == REPO


def test_no_checkout_and_no_packaged_data_stops_with_a_clear_message(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "REPO_ROOT", tmp_path / "not-a-checkout")
    monkeypatch.setattr(paths, "PACKAGED_ROOT", tmp_path / "no-data")
    with pytest.raises(ConfigError, match="neither a checkout of the repository nor an installed package"):
        paths.workflow_root()


def test_packaged_files_cover_what_the_package_reads():
    packaged = _setup_module()
    assert set(packaged) == {"data/published", "data/cases", "workflow/schemas",
                             "workflow/config.yaml"}
    manifest = (REPO / "MANIFEST.in").read_text()
    for rel in packaged:
        assert rel in manifest, f"MANIFEST.in does not ship {rel} in the sdist"


def _build_inputs() -> list[str]:
    """What a clone holds that the build reads: the parts ``.ci/check_install.sh`` copies."""
    script = (REPO / ".ci" / "check_install.sh").read_text()
    match = re.search(r"^for part in (.+); do$", script, re.M)
    assert match, ".ci/check_install.sh: no `for part in ...; do` line naming what it copies"
    return match.group(1).split()


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel ``pip install`` builds, from a copy of what ``.ci/check_install.sh`` copies (no
    stale build/ of the checkout in it), with this environment's setuptools: no network."""
    if importlib.util.find_spec("setuptools") is None:  # Python >= 3.12 venvs come without it
        pytest.fail("setuptools is not installed in this environment; requirements.txt pins it "
                    "(pip install -r requirements.txt)")
    copy = tmp_path_factory.mktemp("copy")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for part in _build_inputs():
        source = REPO / part
        if source.is_dir():
            shutil.copytree(source, copy / part, ignore=ignore)
        else:
            shutil.copy2(source, copy / part)
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
         "-w", str(out), str(copy)],
        capture_output=True, text=True, timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    (path,) = out.glob("replicate-*.whl")
    return path


@pytest.fixture(scope="module")
def built_package(wheel, tmp_path_factory) -> Path:
    """The package as the wheel holds it, unpacked (a pure-Python wheel is the import tree)."""
    lib = tmp_path_factory.mktemp("lib")
    with zipfile.ZipFile(wheel) as archive:
        archive.extractall(lib)
    return lib


def test_license_is_bsd_3_clause_of_the_maintainers():
    text = (REPO / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License\n")
    assert "Copyright (c) 2026, the gear-backlash-replication maintainers" in text
    # the third clause, which MIT and BSD-2-Clause lack
    assert "Neither the name of the copyright holder nor the names of its\n   contributors" in text
    assert PYPROJECT["project"]["license"] == "BSD-3-Clause"


def test_wheel_metadata_declares_the_license_and_ships_its_text(wheel):
    with zipfile.ZipFile(wheel) as archive:
        (info,) = [n for n in archive.namelist() if re.fullmatch(r"replicate-[^/]+\.dist-info/METADATA", n)]
        metadata = email.parser.Parser().parsestr(archive.read(info).decode())
        shipped = archive.read(info.replace("METADATA", "licenses/LICENSE")).decode()
    assert metadata["License-Expression"] == "BSD-3-Clause"
    assert metadata.get_all("License-File") == ["LICENSE"]
    assert shipped == (REPO / "LICENSE").read_text()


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
        "import replicate.settings.paths as c, replicate.settings.schema as s, "
        "replicate.settings.published as p, replicate.results.claims as k, "
        "replicate.physics.backlash as b, replicate.physics.reference_systems as r\n"
        "print(c.__file__); print(c.workflow_root())\n"
        "k.load_claims(); b.read_table1(); b.read_adopted_polynomial(); r.published_reference('lorenz')\n"
        "s.load_schema('case'); s.load_schema('config'); p.load_published_parameters()\n"
        "assert (c.workflow_root() / 'data' / 'cases' / 'paper.yaml').is_file()\n"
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
