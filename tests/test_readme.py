"""Every ```python block of the README runs as written: each in a fresh process, from a temporary directory
outside the repository, with the installed package (what a reader who copies it gets)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```$", README.read_text(), flags=re.S | re.M)


def test_the_readme_has_python_blocks_and_no_repository_paths_in_them():
    assert len(BLOCKS) >= 3
    for block in BLOCKS:
        assert "studies" not in block and "configs/" not in block, block


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs(index, tmp_path):
    done = subprocess.run([sys.executable, "-c", BLOCKS[index]], cwd=tmp_path, capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, f"README block {index + 1} failed:\n{BLOCKS[index]}\n{done.stderr}"
    assert done.stdout.strip(), "a README block should show its result"
