"""The game's defaults and the choices its options allow, stated once.

The command line (game.cli), the renderer (game.render.frame.RenderOptions), headless flights,
the kernel-list recorder and the bench read them from here. This module imports nothing, so that
parsing the command line does not load the renderer.
"""

DEFAULT_WINDOW_SIZE = (1036, 583)
"""The original's window: 1152x648 scaled by 0.9."""
DEFAULT_INTERNAL_SIZE = (345, 194)
"""Render resolution: a third of the window in each direction (an exact 3x scale-up). The renderer
takes 9-14 ms a frame there with 2 threads and 9-18 ms with one (`python -m bench --sizes 345x194`,
2 cores, on different days); in a window the
frame rate is capped by the 60 Hz simulation and shares the cores with the display's software
OpenGL (see game.render_thread). The display scales it up."""
DEFAULT_SCALE = "nearest"
"""Frame-to-window scaling: at the default exact 3x, nearest keeps the picture crisp and is the
cheapest (Tk: 0.6 ms against 4 ms for bilinear at 1036x583; pyglet: about the same either way)."""
MAX_SIZE = 8192
"""The largest width or height the command line accepts (window or render)."""
MIN_INTERNAL_SIZE = 16
"""The smallest render width or height the command line accepts."""

TICKS_PER_FRAME = 2
"""Simulation ticks between two frames of a recorded flight (headless output, the bench): 1/30 s."""

# The renderer's choices (game.render.RenderOptions); the first of each is the default.
DEBUG_VIEWS = ("final", "shadow_map", "bright", "no_bloom", "normals", "shadow_factor")
FXAA_MODES = ("quality", "console", "off")      # as softgfx.post.FXAA_MODES (stated here to import nothing)
BLOOM_LEVELS = (0, 1, 2)                          # bloom at full, half or quarter resolution

# Quality presets (GameRenderer keyword options) of the bench. The write-up's quality is the
# GameRenderer's defaults: a 1024x1024 shadow map with 3x3 PCF, full-resolution MRT (colour +
# bright), 3 x (horizontal + vertical) bloom blur at full resolution, Lottes' full FXAA
# ("quality"). 'fast' trades quality for time; 'nocache' renders the full preset's picture without
# reusing anything from the frame before.
PRESETS: dict[str, dict] = {
    "full": {},
    # Console FXAA measured slower than the quality path here: not used. With damage tracking the
    # half-size bloom measured slower than the full-size one (its downsampling reads the whole
    # bright target every frame, the full-size blur only the glowing spans).
    "fast": {"bloom_levels": 1},
    # The same picture, bit for bit, with nothing kept between frames: what the full preset would
    # cost without damage tracking, the shade cache, FXAA's history and the pre-rendered sky (every
    # block redrawn and every visible pixel shaded every frame).
    "nocache": {"cache_static": False},
}

PRESET_DESCRIPTIONS = {
    "full": "write-up quality: 1024x1024 shadow map + 3x3 PCF, full-res MRT, 3 x (H+V) blur, FXAA quality",
    "fast": "bloom at 1/2 resolution; otherwise as full",
    "nocache": "as full, the same bits, but nothing kept between frames (every block redrawn, no shade "
               "cache, no FXAA history, sky drawn each frame)",
}
