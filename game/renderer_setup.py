"""The renderer a command line asks for: its options from the flags, its models checked up front,
and the game renderer built (with the compile helper on a first run)."""

from __future__ import annotations

import warnings

from game.settings import BLOOM_LEVELS, DEBUG_VIEWS, FXAA_MODES

MODEL_FLAGS = ("ship_obj", "asteroid_obj", "hologram_obj")


class ModelFileError(ValueError):
    """A --ship-obj / --asteroid-obj / --hologram-obj file that cannot be used."""


def render_options(args) -> dict:
    """GameRenderer keyword arguments for the quality and model flags that differ from the defaults.

    The OBJ files are loaded here once, so that a broken file is reported in one line up front."""
    opts: dict = {}
    models = {k: getattr(args, k) for k in MODEL_FLAGS if getattr(args, k, None)}
    if models:
        from softgfx.obj import ObjWarning, load_obj
        for flag, path in models.items():
            try:
                with warnings.catch_warnings():   # the renderer's own load shows them, once
                    warnings.simplefilter("ignore", ObjWarning)
                    load_obj(path)
            except (OSError, ValueError) as e:
                raise ModelFileError(f"--{flag.replace('_', '-')} {path}: {e}") from None
        opts["models"] = models
    if getattr(args, "debug_view", DEBUG_VIEWS[0]) != DEBUG_VIEWS[0]:
        opts["debug_view"] = args.debug_view
    if getattr(args, "fxaa", FXAA_MODES[0]) != FXAA_MODES[0]:
        opts["fxaa"] = args.fxaa
    if getattr(args, "bloom_levels", BLOOM_LEVELS[0]) != BLOOM_LEVELS[0]:
        opts["bloom_levels"] = args.bloom_levels
    if getattr(args, "no_shadows", False):
        opts["shadows"] = False
    if getattr(args, "no_bloom", False):
        opts["bloom"] = False
    return opts


def make_renderer(width: int, height: int, factory=None, options: dict | None = None):
    """The game renderer at width x height, with a profiler (for the F3 overlay). On a first run
    (kernels missing from numba's cache) the compile helper starts here (game.kernel_signatures)."""
    from softgfx.profiler import Profiler
    profiler = Profiler(enabled=True, keep_frames=1)
    if factory is None:
        from game.kernel_signatures import start_compile_helper
        start_compile_helper()   # a first run: a second process compiles beside this one
        from game.render import GameRenderer
        factory = GameRenderer
    return factory(width, height, profiler=profiler, **(options or {}))
