"""How the game's colour textures are stored, and the 1x1 flat textures built in that storage.

Shared by the procedural assets (assets.py) and the user's OBJ models (custom_models.py), so that
every program compiles for one texture signature.
"""
from __future__ import annotations

import numpy as np

from softgfx.texture import Texture

# How colour textures are stored. 'uint8' (as the original's PNG textures were on its GPU) quarters
# the memory, but measured side by side it was not faster here (the conversion costs what the
# bandwidth saves), so float32 it is. One storage for all: each program compiles for one signature.
TEXTURE_STORAGE = "float32"


def flat_texture(rgba, name: str) -> Texture:
    """A 1x1 texture of one colour, nearest-filtered, in the game's texture storage."""
    return Texture(np.array([[rgba]], np.float32), filter="nearest", name=name, storage=TEXTURE_STORAGE)
