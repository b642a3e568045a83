"""Atomic result files: complete or absent, with ordinary permissions."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from gearsym.results import write_bytes_atomic, write_csv_atomic, write_json_atomic


def test_written_file_has_the_permissions_of_an_ordinary_file(tmp_path: Path) -> None:
    """A result file is readable by others as open(path, 'w') would make it (0666 less the umask), not 0600."""
    previous = os.umask(0o022)
    try:
        path = write_json_atomic(tmp_path / "a" / "r.json", {"x": 1.0})
    finally:
        os.umask(previous)
    assert path.read_text().strip().startswith("{")
    assert os.stat(path).st_mode & 0o777 == 0o644


def test_failed_write_leaves_neither_file_nor_temporary(tmp_path: Path) -> None:
    """A write that fails half-way leaves the destination absent and no temporary file behind."""

    class Boom:
        def __iter__(self):
            yield [1]
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        write_csv_atomic(tmp_path / "t.csv", ["a"], Boom())
    assert list(tmp_path.iterdir()) == []
    write_bytes_atomic(tmp_path / "t.bin", b"ok")
    assert [p.name for p in tmp_path.iterdir()] == ["t.bin"]
