"""softgfx.post: the post-processing layer (bloom blur, resampling, FXAA, final composite).

Images are C-contiguous float32 arrays of shape (H, W, 4) (RGBA, HDR, not clamped), row 0
at the bottom of the screen (GL convention); the composite writes uint8 (H, W, 3) in image
order (row 0 at the top).  All kernels are numba ``prange`` loops over rows: deterministic
and identical for any thread count.

``PostChain`` runs a stream of frames' bloom and composite, incrementally where the frame's damage
allows.  Its parts, as in the original program::

    chain = BloomChain(h, w, levels=1)         # once: bloom at 1/2 resolution (0: full, 2: 1/4)
    ...
    bloom = chain.run(bright)                  # box-downsample, 3 x (horizontal + vertical) blur
    fxaa_composite(color, luma_tmp, bloom, vignette, flash_alpha, rgb8, quality=True)

``fxaa_composite`` is bit-identical to ``fxaa_quality``/``fxaa_console`` followed by
``composite_to_rgb8``, without the full-size intermediate.  Given an ``FxaaHistory``
(``history=``), FXAA quality decides again only where the luma changed since the last frame.

The kernels call helpers across these modules (resample <- fxaa <- composite); that is
safe with numba's disk cache because ``softgfx`` keys the cache on a hash of all sources.
"""

from .blur import BLOOM_WEIGHTS, BloomChain, blur_pass, gaussian_blur
from .chain import FXAA_MODES, PostChain
from .composite import composite_to_rgb8, fxaa_composite, to8, to_rgb8
from .fxaa import (EDGE_THRESHOLD, EDGE_THRESHOLD_MIN, FXAA_PRESETS, QUALITY_STEPS, SUBPIX,
                   compute_luma, fxaa_console, fxaa_quality)
from .fxaa_history import FxaaHistory
from .resample import downsample_box2, half_size, upsample_bilinear

__all__ = [
    "BLOOM_WEIGHTS", "BloomChain", "blur_pass", "gaussian_blur", "FXAA_MODES", "PostChain",
    "composite_to_rgb8", "fxaa_composite", "to8", "to_rgb8",
    "EDGE_THRESHOLD", "EDGE_THRESHOLD_MIN", "FXAA_PRESETS", "QUALITY_STEPS", "SUBPIX",
    "compute_luma", "fxaa_console", "fxaa_quality", "FxaaHistory",
    "downsample_box2", "half_size", "upsample_bilinear",
]
