"""prcli/io.py: atomic writes leave readable files, and an identical file untouched ("unchanged", not "wrote")."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from typer.testing import CliRunner

from prcli.cli import app
from prcli.io import FILE_MODE, atomic_write_json, atomic_write_text, no_clobber, wrote
from prcli.train.logs import truncate_metrics

runner = CliRunner()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_written_files_get_the_umask_mode_not_mkstemps_private_0600(tmp_path: Path) -> None:
    """Results must be readable by a collaborator: 0644 under the usual umask 022, as open() would give."""
    assert FILE_MODE == 0o666 & ~_umask()
    text = atomic_write_text(tmp_path / "a.md", "x\n")
    data = atomic_write_json(tmp_path / "b.json", {"a": 1})
    with no_clobber():
        staged = atomic_write_text(tmp_path / "c.md", "y\n")
    for path in (text, data, staged):
        assert _mode(path) == FILE_MODE, oct(_mode(path))
        assert _mode(path) & 0o044 == 0o044 & ~_umask()  # group and others may read unless the umask forbids it


def test_metrics_cut_back_on_resume_keep_their_mode(tmp_path: Path) -> None:
    metrics = tmp_path / "metrics.jsonl"
    with open(metrics, "w") as f:  # as the trainer appends to it
        f.write('{"iteration": 1}\n{"iteration": 2}\n')
    before = _mode(metrics)
    truncate_metrics(metrics, 1)
    assert metrics.read_text() == '{"iteration": 1}\n' and _mode(metrics) == before == FILE_MODE


def test_an_identical_file_is_left_untouched_and_said_to_be_unchanged(tmp_path: Path) -> None:
    path = atomic_write_text(tmp_path / "t.md", "same\n")
    assert wrote(path) == f"wrote {path}"
    os.utime(path, (1_000_000, 1_000_000))
    atomic_write_text(path, "same\n")
    assert path.stat().st_mtime == 1_000_000 and wrote(path) == f"unchanged {path}"
    with no_clobber():
        atomic_write_text(path, "same\n")
    assert path.stat().st_mtime == 1_000_000 and wrote(path) == f"unchanged {path}"
    atomic_write_text(path, "other\n")
    assert path.read_text() == "other\n" and wrote(path) == f"wrote {path}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.md"]  # no temporary file left behind


def test_commands_say_unchanged_for_outputs_they_did_not_touch(tmp_path: Path) -> None:
    args = ["plot", "payoffs", "attack_defense", "--out", str(tmp_path)]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs and all(f"wrote {p}" in first.stdout for p in pngs)
    assert all(_mode(p) == FILE_MODE for p in pngs)
    again = runner.invoke(app, args)
    assert again.exit_code == 0, again.output
    assert all(f"unchanged {p}" in again.stdout for p in pngs) and "wrote" not in again.stdout


def test_a_demo_rerun_says_unchanged(tmp_path: Path) -> None:
    from prcli.experiments.demo import solve_small_games

    first: list[str] = []
    solve_small_games(tmp_path, first.append)
    again: list[str] = []
    solve_small_games(tmp_path, again.append)
    written = [line.strip() for line in first if line.strip().startswith("wrote ")]
    assert written and [line.strip() for line in again if "wrote" in line or "unchanged" in line] == [
        line.replace("wrote ", "unchanged ", 1) for line in written
    ]
