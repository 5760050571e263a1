"""Hatch build hook: bake rimless's git revision into the wheel.

An installed wheel has no checkout to ask, so provenance.git_revision reads
``rimless/_build_revision.txt``, written here when the wheel is built from a checkout of
rimless (pip install from a clone or a git URL). The revision comes from
provenance.git_revision itself, so the rule for what counts as rimless's checkout is
written once. An editable install asks git at run time instead, and a build from an
sdist (no checkout) bakes nothing: the revision is then ``"unknown"``.
"""

from __future__ import annotations

import importlib.util
import tempfile
from pathlib import Path
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface


class RevisionHook(BuildHookInterface):
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        if self.target_name != "wheel" or version == "editable":
            return
        pkg = Path(self.root) / "src" / "rimless"
        spec = importlib.util.spec_from_file_location("_rimless_provenance",
                                                      pkg / "provenance.py")
        assert spec is not None and spec.loader is not None
        provenance = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(provenance)
        rev = provenance.git_revision(pkg)
        if rev == "unknown":
            return
        self._tmp = tempfile.TemporaryDirectory()
        path = Path(self._tmp.name) / provenance.BUILD_REVISION_FILE
        path.write_text(rev + "\n")
        build_data["force_include"][str(path)] = f"rimless/{provenance.BUILD_REVISION_FILE}"

    def finalize(self, version: str, build_data: dict[str, Any], artifact_path: str) -> None:
        tmp = getattr(self, "_tmp", None)
        if tmp is not None:
            tmp.cleanup()
