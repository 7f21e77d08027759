"""The kernels the game's start needs, written down for a first run's compile helper.

`kernel_signatures.json` lists, in the order of first use, every kernel (with its argument types)
that starting the game calls: building the renderer and its assets from scratch, and the warm-up
renders (game.warm_up) at the default settings; then those first called during play,
found by flying the autopilot for PLAY_TICKS ticks of the worlds PLAY_SEEDS (every tick rendered,
as the game does). On a first run `start_compile_helper` hands it to softgfx.precompile: a second
process compiles the list from its end while the game compiles from its start (measured here, 2
cores, empty caches: the start's compile took 64 s instead of 115 s). The kernels play needs are
the list's end, so the helper compiles them first and play does not stop to compile them (without
the list, the second frame of play compiled two shade-cache kernels, and later frames two more).
Other settings need a few other kernels, compiled on first use as before.

After changing a kernel's arguments (or adding one), write the list again:

    python -m game.kernel_signatures            # rewrites game/kernel_signatures.json
    python -m game.kernel_signatures --check    # exit status 1 if the file is out of date

tests/test_precompile.py fails while the file is out of date (an out-of-date list costs a first
run time, never correctness).
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

LIST_PATH = Path(__file__).with_name("kernel_signatures.json")
RECORD_SEED = 1
PLAY_SEEDS = (2,)
PLAY_TICKS = 150


def record() -> list:
    """The kernel list of the game's start, recorded in this process (kernels compiled or not):
    the renderer built at the default internal size and settings, its assets built afresh (in an
    empty temporary asset cache, as on a first run), the warm-up renders, then PLAY_TICKS ticks of
    the autopilot in each of the worlds PLAY_SEEDS, every tick rendered."""
    from softgfx.precompile import SignatureRecorder

    from game.render import GameRenderer
    from game.session import Session
    from game.settings import DEFAULT_INTERNAL_SIZE
    from game.sim import Autopilot, World
    from game.warm_up import WARM_UP_RENDERS, warm_up_worlds

    before = os.environ.get("SPACEFLIGHT_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="spaceflight-assets-") as assets:
        os.environ["SPACEFLIGHT_CACHE_DIR"] = assets
        try:
            with SignatureRecorder() as recorder:
                renderer = GameRenderer(*DEFAULT_INTERNAL_SIZE)
                for world in warm_up_worlds(RECORD_SEED, False, WARM_UP_RENDERS):
                    renderer.render(world)
                for seed in PLAY_SEEDS:
                    play = Session(World(seed), renderer, Autopilot(seed).decide)
                    for _ in range(PLAY_TICKS):
                        play.step(1)
        finally:
            if before is None:
                del os.environ["SPACEFLIGHT_CACHE_DIR"]
            else:
                os.environ["SPACEFLIGHT_CACHE_DIR"] = before
    return recorder.entries


def start_compile_helper():
    """Start the compile helper when kernels of the list are missing from numba's cache (see
    softgfx.precompile.start_helper); returns it, or None."""
    from softgfx.precompile import start_helper

    import game.render  # noqa: F401 (writes the modules of its shader programs, which the list names)
    return start_helper(LIST_PATH)


def main(argv=None) -> int:
    from softgfx.precompile import SignatureError, load, save
    argv = sys.argv[1:] if argv is None else argv
    if argv not in ([], ["--check"]):
        print("usage: python -m game.kernel_signatures [--check]", file=sys.stderr)
        return 2
    entries = record()
    if argv == ["--check"]:
        try:
            current = load(LIST_PATH)
        except SignatureError:
            current = None
        if current != entries:
            print(f"{LIST_PATH} is out of date: run python -m game.kernel_signatures", file=sys.stderr)
            return 1
        print(f"{LIST_PATH}: up to date ({len(entries)} kernel signatures)")
        return 0
    save(LIST_PATH, entries)
    print(f"wrote {LIST_PATH} ({len(entries)} kernel signatures)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
