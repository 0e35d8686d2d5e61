"""Build hook: ship the files the package reads inside an installed (non-editable) package.

They live where the workflow reads them -- ``data/published/``, ``data/cases/`` (the named cases),
``workflow/schemas/``, ``workflow/config.yaml`` -- and stay the one source: building a wheel copies
them into ``replicate/_data/`` with the same layout, which ``replicate.settings.paths.default_root``
uses when the package does not run from a checkout. An editable install reads the checkout itself. The sdist
carries them too (``MANIFEST.in``), so a wheel built from it is complete.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
#: Paths (relative to the repository) copied into the package; ``tests/workflow/test_packaging.py`` checks
#: that every file the package opens by default is among them.
PACKAGED = ("data/published", "data/cases", "workflow/schemas", "workflow/config.yaml")


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        target = Path(self.build_lib) / "replicate" / "_data"
        if target.exists():
            shutil.rmtree(target)
        for rel in PACKAGED:
            source = HERE / rel
            if not source.exists():
                raise FileNotFoundError(f"{source}: needed in the package (setup.py PACKAGED) but missing")
            dest = target / rel
            dest.parent.mkdir(parents=True, exist_ok=True)
            if source.is_dir():
                shutil.copytree(source, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".*"))
            else:
                shutil.copy2(source, dest)


setup(cmdclass={"build_py": BuildPyWithData})
