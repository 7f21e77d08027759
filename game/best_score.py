"""The best score, kept between runs in a small JSON file in the user's data directory.

Where: $SPACEFLIGHT_DATA_DIR/best_score.json if that variable is set, else
$XDG_DATA_HOME/spaceflight/best_score.json, else ~/.local/share/spaceflight/best_score.json.
Contents: {"best_score": <non-negative int>}.

A best score is not worth a crash: a missing file reads as 0 silently; a corrupt or unreadable
file, or a directory we cannot write, is reported in one line on stderr and otherwise ignored.
Saving writes a temporary file next to the target and renames it over (os.replace), so a crash
mid-write never leaves a half-written file behind.
"""

import json
import numbers
import os
import sys
import tempfile
from pathlib import Path

FILE_NAME = "best_score.json"
APP_DIR_NAME = "spaceflight"
DATA_DIR_ENV = "SPACEFLIGHT_DATA_DIR"


def default_best_score_path() -> Path:
    """Where the best score lives by default (see the module docstring)."""
    override = os.environ.get(DATA_DIR_ENV)
    if override:
        return Path(override) / FILE_NAME
    xdg = os.environ.get("XDG_DATA_HOME")
    base = Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".local" / "share"
    return base / APP_DIR_NAME / FILE_NAME


def _warn(message: str) -> None:
    print(f"spaceflight: {message}", file=sys.stderr)


def load_best_score(path=None) -> int:
    """The saved best score, or 0 if there is none or the file cannot be used."""
    target = Path(path) if path is not None else default_best_score_path()
    try:
        text = target.read_text(encoding="utf-8")
    except FileNotFoundError:
        return 0
    except (OSError, UnicodeDecodeError) as e:
        reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        _warn(f"cannot read best score {str(target)!r} ({reason}); starting from 0")
        return 0
    try:
        value = json.loads(text)["best_score"]
    except (ValueError, KeyError, TypeError):
        value = None
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        _warn(f"best score file {str(target)!r} is corrupt; ignoring it")
        return 0
    return value


def save_best_score(score: int, path=None) -> bool:
    """Save `score` as the best score; True if written, False (after one line on stderr) if not."""
    if isinstance(score, bool) or not isinstance(score, numbers.Integral) or score < 0:
        raise ValueError(f"a best score is a non-negative integer, got {score!r}")
    score = int(score)
    target = Path(path) if path is not None else default_best_score_path()
    temp_name = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, temp_name = tempfile.mkstemp(prefix=".best_score.", suffix=".tmp", dir=target.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump({"best_score": score}, f)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(temp_name, target)
        temp_name = None
        return True
    except OSError as e:
        _warn(f"cannot save best score to {str(target)!r} ({e.strerror or e})")
        return False
    finally:
        if temp_name is not None:
            try:
                os.unlink(temp_name)
            except OSError:
                pass
