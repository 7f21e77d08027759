"""What the program says to the terminal it was started from: one-line messages, exit statuses,
and Ctrl+C turned into a clean stop."""

from __future__ import annotations

import contextlib
import signal
import sys

EXIT_OK = 0
EXIT_FAILURE = 1                  # anything unexpected (a traceback)
EXIT_USAGE = 2                    # bad arguments, an unusable file, no display: one line on stderr
EXIT_INTERRUPTED = 130            # a headless flight stopped with Ctrl+C


def say(message: str) -> None:
    """One line for the user on stderr."""
    print(f"spaceflight: {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def on_interrupt(callback):
    """Ctrl+C in the terminal calls `callback` (the game quits as with Esc, a flight stops after
    the frame it is on) instead of raising KeyboardInterrupt, which inside a kernel call would end
    in a wall of numba errors. A second Ctrl+C interrupts at once, as usual."""
    def handler(signum, frame):
        signal.signal(signal.SIGINT, signal.default_int_handler)
        callback()

    try:
        before = signal.signal(signal.SIGINT, handler)
    except ValueError:                    # not the main thread: leave Ctrl+C alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)
