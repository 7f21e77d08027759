"""Tests of game.best_score: default location, round trip, and that bad files never crash."""

import json
import os
import stat
from pathlib import Path

import pytest

from game.best_score import default_best_score_path, load_best_score, save_best_score


def stderr_lines(capsys):
    return [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def test_missing_file_reads_as_zero_silently(tmp_path, capsys):
    assert load_best_score(tmp_path / "nothing" / "best_score.json") == 0
    assert stderr_lines(capsys) == []


def test_round_trip_and_atomic_write(tmp_path, capsys):
    path = tmp_path / "deeper" / "dir" / "best_score.json"   # directories are created
    assert save_best_score(42, path) is True
    assert json.loads(path.read_text()) == {"best_score": 42}
    assert load_best_score(path) == 42
    assert save_best_score(7, path) is True                  # overwrites what was there
    assert load_best_score(path) == 7
    assert sorted(p.name for p in path.parent.iterdir()) == ["best_score.json"]   # no temp left
    assert stderr_lines(capsys) == []


@pytest.mark.parametrize("content", [b"", b"{", b"not json at all", b"\xff\xfe\x00garbage",
                                     b"[1, 2]", b"42", b'{"best": 3}', b'{"best_score": -1}',
                                     b'{"best_score": 2.5}', b'{"best_score": "9"}',
                                     b'{"best_score": true}', b'{"best_score": null}'])
def test_corrupt_file_is_reported_in_one_line_and_ignored(tmp_path, capsys, content):
    path = tmp_path / "best_score.json"
    path.write_bytes(content)
    assert load_best_score(path) == 0
    lines = stderr_lines(capsys)
    assert len(lines) == 1 and str(path) in lines[0]


def test_a_directory_in_place_of_the_file_is_reported(tmp_path, capsys):
    path = tmp_path / "best_score.json"
    path.mkdir()
    assert load_best_score(path) == 0
    assert len(stderr_lines(capsys)) == 1
    assert save_best_score(3, path) is False
    assert len(stderr_lines(capsys)) == 1


def _chmod_is_effective(directory: Path) -> bool:
    """False when running as root (or similar), where permission bits do not stop us."""
    return not os.access(directory, os.W_OK)


def test_unwritable_directory_is_reported_in_one_line(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        if not _chmod_is_effective(locked):
            pytest.skip("permission bits are not enforced for this user (root?)")
        assert save_best_score(10, locked / "best_score.json") is False
        assert save_best_score(10, locked / "sub" / "best_score.json") is False
        lines = stderr_lines(capsys)
        assert len(lines) == 2 and all("locked" in line for line in lines)
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(stat.S_IRWXU)


def test_unreadable_file_is_reported_in_one_line(tmp_path, capsys):
    path = tmp_path / "best_score.json"
    assert save_best_score(5, path)
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):
            pytest.skip("permission bits are not enforced for this user (root?)")
        assert load_best_score(path) == 0
        lines = stderr_lines(capsys)
        assert len(lines) == 1 and str(path) in lines[0]
    finally:
        path.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_default_location(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("SPACEFLIGHT_DATA_DIR", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    assert default_best_score_path() == tmp_path / "xdg" / "spaceflight" / "best_score.json"
    monkeypatch.setenv("XDG_DATA_HOME", "relative/ignored")   # the XDG spec: absolute paths only
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    expected_home = tmp_path / "home" / ".local" / "share" / "spaceflight" / "best_score.json"
    assert default_best_score_path() == expected_home
    monkeypatch.delenv("XDG_DATA_HOME")
    assert default_best_score_path() == expected_home
    monkeypatch.setenv("SPACEFLIGHT_DATA_DIR", str(tmp_path / "override"))
    assert default_best_score_path() == tmp_path / "override" / "best_score.json"
    assert save_best_score(99) is True                       # path=None uses the default
    assert (tmp_path / "override" / "best_score.json").exists()
    assert load_best_score() == 99
    assert not expected_home.exists()
    assert stderr_lines(capsys) == []


def test_invalid_scores_are_refused():
    for bad in (-1, 1.5, "3", True, None):
        with pytest.raises(ValueError):
            save_best_score(bad, "/nonexistent/never/written.json")


def test_a_file_in_place_of_the_directory_is_reported(tmp_path, capsys):
    """Works even as root: the data 'directory' is a regular file, so nothing can go in it."""
    blocker = tmp_path / "spaceflight"
    blocker.write_text("I am a file")
    assert save_best_score(10, blocker / "best_score.json") is False
    assert load_best_score(blocker / "best_score.json") == 0
    lines = stderr_lines(capsys)
    assert len(lines) == 2 and all(str(blocker) in line for line in lines)
    assert blocker.read_text() == "I am a file"
