"""Every ```python block of README.md runs as written, in a fresh
namespace and a temporary working directory (a block may write files)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.M | re.S)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 5


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_block_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = compile(BLOCKS[index], f"README.md python block {index + 1}", "exec")
    exec(code, {"__name__": f"readme_block_{index + 1}"})


def test_the_console_script_the_readme_names_runs():
    """The README promises `pam` as a console script beside `python -m pam`."""
    import subprocess
    import sys

    assert "`.venv/bin/pam" in README.read_text()
    script = Path(sys.executable).parent / "pam"
    assert script.exists(), "the package's console script is not installed"
    listed = subprocess.run([str(script), "list"], capture_output=True, text=True, check=True).stdout
    assert "fig8 " in listed and "seed003-rig" in listed
