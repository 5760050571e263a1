"""provenance.git_revision records rimless's own revision, never that of a repository that
merely contains a copy of the package."""

import shutil
import subprocess
from pathlib import Path

import pytest

import rimless
from rimless.provenance import git_revision

PKG = Path(rimless.__file__).resolve().parent
# Caches, and the revision baked into an installed wheel (a copy of which would rightly report
# it): the copies below are of the source files alone.
_NOT_COPIED = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "_build_revision.txt")
GIT = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "init.defaultBranch=main"]


def _head(repo: Path) -> str:
    return subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()


def _repo_with_copy(root: Path, pyproject: str) -> Path:
    """A git repository laid out like rimless's (pyproject naming rimless, the package at
    src/rimless, committed) whose history is its own: a vendored copy, not a checkout."""
    subprocess.run(GIT + ["init", "-q", str(root)], check=True)
    (root / "pyproject.toml").write_text(pyproject)
    shutil.copytree(PKG, root / "src" / "rimless", ignore=_NOT_COPIED)
    subprocess.run(GIT + ["-C", str(root), "add", "."], check=True)
    subprocess.run(GIT + ["-C", str(root), "commit", "-qm", "vendor rimless"], check=True)
    return root / "src" / "rimless"


def test_a_copy_in_another_repository_is_not_reported(tmp_path):
    """Same layout, same pyproject name, the copy committed: still not rimless's history,
    so its commit is never recorded."""
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    copy = _repo_with_copy(tmp_path / "theirs", pyproject)
    rev = git_revision(copy)
    assert _head(tmp_path / "theirs") not in rev
    assert rev == git_revision(tmp_path / "nowhere" / "rimless")  # as for no checkout at all


def test_a_venv_inside_a_users_repository_is_not_reported(tmp_path):
    """The installed package under the user's repository (an untracked venv in it)."""
    user = tmp_path / "user"
    subprocess.run(GIT + ["init", "-q", str(user)], check=True)
    (user / "analysis.py").write_text("import rimless\n")
    subprocess.run(GIT + ["-C", str(user), "add", "."], check=True)
    subprocess.run(GIT + ["-C", str(user), "commit", "-qm", "mine"], check=True)
    site = user / ".venv" / "lib" / "site-packages" / "rimless"
    shutil.copytree(PKG, site, ignore=_NOT_COPIED)
    assert _head(user) not in git_revision(site)


def test_an_installed_wheel_reports_the_revision_baked_at_build(tmp_path):
    """No checkout around the package: the revision hatch_build.py wrote into the wheel."""
    from rimless.provenance import BUILD_REVISION_FILE

    site = tmp_path / "site-packages" / "rimless"
    shutil.copytree(PKG, site, ignore=_NOT_COPIED)
    bare = git_revision(site)
    assert bare == git_revision(tmp_path / "nowhere" / "rimless")
    (site / BUILD_REVISION_FILE).write_text("0123abcd" * 5 + "\n")
    assert git_revision(site) == "0123abcd" * 5


def test_this_checkout_reports_its_head():
    root = PKG.parents[1]
    if not (root / ".git").exists():
        pytest.skip("rimless is not imported from a git checkout here")
    rev = git_revision()
    assert rev.split()[0] == _head(root)
    assert rev in (_head(root), _head(root) + " (modified)")
