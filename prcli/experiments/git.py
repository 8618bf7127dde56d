"""The few git operations a sweep needs: which commit the code is, and committing one exported run.

Every call runs ``git -C <dir>`` with the caller's ``GIT_DIR``/``GIT_WORK_TREE``/``GIT_INDEX_FILE``
removed from the environment, so the repository is the one that contains the directory, whatever git
hook or worktree the sweep was started from.
"""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from prcli.errors import PrcliError

_GIT_ENV = ("GIT_DIR", "GIT_WORK_TREE", "GIT_INDEX_FILE", "GIT_OBJECT_DIRECTORY", "GIT_PREFIX")
#: a commit that found ``index.lock`` (someone else committing) is retried this many times
LOCK_RETRIES = 5
LOCK_SLEEP_S = 1.0


def git(where: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """``git -C where args...`` (never raises on a non-zero exit; ``FileNotFoundError`` without git)."""
    env = {k: v for k, v in os.environ.items() if k not in _GIT_ENV}
    return subprocess.run(["git", "-C", str(where), *args], capture_output=True, text=True, env=env, check=False)


def _existing(path: Path) -> Path:
    path = path.resolve()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def code_version(repo: Path) -> dict[str, object]:
    """``{"commit", "dirty", "checkout"}`` of the checkout at ``repo`` (commit None when it is not a git checkout).

    ``dirty`` is whether tracked files outside ``results/`` differ from the commit: results being
    written (runs, exports) say nothing about the code that produced them. ``checkout`` is
    ``"primary"`` or ``"linked worktree"`` (a ``git worktree add`` snapshot, as README "Long sweeps"
    recommends); the checkout's path is not recorded, since it names a directory on one machine only.
    """
    try:
        head = git(repo, "rev-parse", "HEAD")
        status = git(repo, "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results")
        dirs = git(repo, "rev-parse", "--absolute-git-dir", "--git-common-dir")
    except FileNotFoundError:
        return {"commit": None, "dirty": None, "checkout": None}
    if head.returncode != 0:
        return {"commit": None, "dirty": None, "checkout": None}
    checkout = None
    if dirs.returncode == 0 and len(lines := dirs.stdout.split()) == 2:
        git_dir, common = Path(lines[0]), Path(lines[1])
        common = common if common.is_absolute() else (repo / common)
        checkout = "primary" if git_dir.resolve() == common.resolve() else "linked worktree"
    return {"commit": head.stdout.strip(), "dirty": bool(status.stdout.strip()), "checkout": checkout}


@dataclass(frozen=True)
class GitTarget:
    """The git work tree that holds an export directory: where ``--git-commit`` commits."""

    top: Path
    git_dir: Path

    @staticmethod
    def containing(path: Path) -> GitTarget:
        """The work tree containing ``path`` (which may not exist yet); ``PrcliError`` if none, or if it is ignored.

        Also checks that git knows who commits (user.name/email), so that no run is trained only for
        every commit to fail.
        """
        where = _existing(path)
        try:
            top = git(where, "rev-parse", "--show-toplevel")
        except FileNotFoundError:
            raise PrcliError("--git-commit needs git on PATH; install git or leave out --git-commit") from None
        if top.returncode != 0:
            raise PrcliError(
                f"--git-commit: the export directory {path} is not inside a git work tree; "
                "export into a clone (e.g. its results/sweeps/<name>) or leave out --git-commit"
            )
        root = Path(top.stdout.strip())
        rel = path.resolve().relative_to(root.resolve())
        if git(root, "check-ignore", "-q", "--no-index", "--", str(rel / "sweep.json")).returncode == 0:
            raise PrcliError(f"--git-commit: {path} is ignored by git in {root}; export elsewhere, e.g. results/sweeps/")
        if git(root, "var", "GIT_COMMITTER_IDENT").returncode != 0:
            raise PrcliError(f"--git-commit: git in {root} does not know who commits; set user.name and user.email")
        git_dir = Path(git(root, "rev-parse", "--absolute-git-dir").stdout.strip())
        return GitTarget(root, git_dir)

    def commit(self, paths: Sequence[Path], message: str, *, retries: int = LOCK_RETRIES, sleep_s: float = LOCK_SLEEP_S) -> str:
        """Commit exactly ``paths`` (files or directories) and return the new commit, "" if nothing changed.

        Other staged or unstaged work in the repository is left as it was (``git commit --only``). A
        busy index (``index.lock``: someone else is committing) is retried ``retries`` times,
        ``sleep_s`` apart. ``PrcliError`` with git's message when the commit fails.
        """
        rel = [str(Path(p).resolve().relative_to(self.top.resolve())) for p in paths]
        error = ""
        for attempt in range(retries + 1):
            if attempt:
                time.sleep(sleep_s)
            if not git(self.top, "status", "--porcelain", "--", *rel).stdout.strip():
                return ""
            steps = [("add", "--", *rel), ("commit", "--only", "--quiet", "-m", message, "--", *rel)]
            for step in steps:
                done = git(self.top, *step)
                if done.returncode != 0:
                    lines = (done.stderr or done.stdout).strip().splitlines()
                    error = lines[0] if lines else f"git {step[0]} exited {done.returncode}"
                    break
            else:
                return git(self.top, "rev-parse", "--short", "HEAD").stdout.strip()
            if not ((self.git_dir / "index.lock").exists() or "index.lock" in error):
                break
        raise PrcliError(f"git commit in {self.top} failed: {error}")
