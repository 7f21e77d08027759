"""User-facing warnings on one line each: `spaceflight: warning: <message>` on stderr.

Python's default format adds the warning's category and the line of our source code that raised
it; a player needs only the message (a model's file and line, what is missing, what is used
instead). Other warnings keep Python's format.
"""
from __future__ import annotations

import sys
import warnings

from softgfx.obj import ObjWarning

from .assets.cache import AssetCacheWarning

USER_FACING = (ObjWarning, AssetCacheWarning)


def format_user_warning(message) -> str:
    """The one line shown for a user-facing warning (newline included)."""
    return f"spaceflight: warning: {' '.join(str(message).split())}\n"


def install() -> None:
    """Show USER_FACING warnings as one line each from now on (idempotent)."""
    if getattr(warnings.showwarning, "_spaceflight", False):
        return
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, USER_FACING):
            stream = sys.stderr if file is None else file
            try:
                stream.write(format_user_warning(message))
            except (OSError, AttributeError):   # no usable stderr: drop it, as Python does
                pass
        else:
            previous(message, category, filename, lineno, file, line)

    show._spaceflight = True
    warnings.showwarning = show
