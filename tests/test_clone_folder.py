"""A clone folder named ``prcli`` on the import path (a script beside the clone) must not hide the package.

Python takes such a folder for a namespace package ``prcli``; the editable install's finder then supplies the
package's modules, except where a top-level folder of the clone has a module's name (``configs/`` hid
``prcli/configs.py``). No top-level folder may share a name with a module of the package.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_no_top_level_folder_shares_a_name_with_a_module() -> None:
    folders = {p.name for p in ROOT.iterdir() if p.is_dir() and not p.name.startswith(".")}
    modules = {p.stem for p in (ROOT / "prcli").iterdir() if p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists())}
    assert not folders & modules, f"top-level folders {sorted(folders & modules)} hide prcli modules of the same name"


def test_a_script_beside_a_clone_named_prcli_imports_the_package(tmp_path: Path) -> None:
    (tmp_path / "prcli").symlink_to(ROOT, target_is_directory=True)
    script = "import prcli.api as pr; g = pr.load('attack_defense'); print(g.name)"
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith("attack_defense")
