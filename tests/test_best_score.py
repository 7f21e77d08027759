"""Tests of game.best_score: default location, round trip, and that bad files never crash."""

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from game.best_score import default_best_score_path, load_best_score, save_best_score

ROOT = Path(__file__).resolve().parent.parent
NOBODY = 65534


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


def run_bound_by_permissions(code: str, *args: str) -> subprocess.CompletedProcess:
    """Run `code` (with sys.argv[1:] = args) in a child process that permission bits bind: the
    same user when that is not root; as root (CI runs so), the child drops to the user nobody,
    for whom root's files with mode 0 or 0o555 are unreadable or unwritable as for anyone.

    As nobody the child may not reach this checkout (a clone inside a 0700 directory), so it
    imports a copy of game/best_score.py (standard library only) from a directory of its own,
    with an interpreter nobody can run."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SPACEFLIGHT_", "PYTHON"))}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    if os.geteuid() != 0:
        env["PYTHONPATH"] = str(ROOT)
        return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                              env=env, cwd="/", timeout=120)
    extra = dict(user=NOBODY, group=NOBODY, extra_groups=[])
    env["HOME"] = "/nonexistent"
    with tempfile.TemporaryDirectory(prefix="best-score-code-") as d:
        os.chmod(d, 0o755)
        package = Path(d) / "game"
        package.mkdir(mode=0o755)
        (package / "__init__.py").write_text("")
        shutil.copyfile(ROOT / "game" / "best_score.py", package / "best_score.py")
        for f in package.iterdir():
            f.chmod(0o644)
        env["PYTHONPATH"] = d
        for exe in (sys.executable, "/usr/bin/python3", shutil.which("python3")):
            if not exe:
                continue
            try:
                proc = subprocess.run([exe, "-c", code, *args], capture_output=True, text=True, env=env,
                                      cwd="/", timeout=120, **extra)
            except PermissionError:      # nobody cannot reach this interpreter: try the next
                continue
            return proc
    pytest.fail("no Python interpreter that the user nobody may run (tried this one, /usr/bin/python3)")


@pytest.fixture
def shared_tmp():
    """A temporary directory that the child of run_bound_by_permissions can reach (pytest's
    tmp_path lies under a directory only its owner may enter)."""
    d = Path(tempfile.mkdtemp(prefix="best-score-"))
    d.chmod(0o755)
    try:
        yield d
    finally:
        for p in d.rglob("*"):
            p.chmod(stat.S_IRWXU)
        shutil.rmtree(d)


UNWRITABLE = r"""
import json, os, sys
from game.best_score import save_best_score
locked = sys.argv[1]
writable = os.access(locked, os.W_OK)
print(json.dumps([writable, save_best_score(10, os.path.join(locked, "best_score.json")),
                  save_best_score(10, os.path.join(locked, "sub", "best_score.json"))]))
"""


def test_unwritable_directory_is_reported_in_one_line(shared_tmp):
    locked = shared_tmp / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH | stat.S_IXOTH)
    proc = run_bound_by_permissions(UNWRITABLE, str(locked))
    assert proc.returncode == 0, proc.stderr
    writable, first, second = json.loads(proc.stdout)
    assert writable is False, "the child could write the directory: the test proves nothing"
    assert first is False and second is False
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 2 and all("locked" in line for line in lines), lines
    assert list(locked.iterdir()) == []


UNREADABLE = r"""
import json, os, sys
from game.best_score import load_best_score
print(json.dumps([os.access(sys.argv[1], os.R_OK), load_best_score(sys.argv[1])]))
"""


def test_unreadable_file_is_reported_in_one_line(shared_tmp):
    path = shared_tmp / "best_score.json"
    assert save_best_score(5, path)
    path.chmod(0)
    proc = run_bound_by_permissions(UNREADABLE, str(path))
    assert proc.returncode == 0, proc.stderr
    readable, score = json.loads(proc.stdout)
    assert readable is False, "the child could read the file: the test proves nothing"
    assert score == 0
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and str(path) in lines[0], lines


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
