"""The game's renderer: a SpaceFlight frame drawn by softgfx (see frame.py for the pass order)."""
from .frame import DEBUG_VIEWS, GameRenderer, RenderOptions

__all__ = ["GameRenderer", "RenderOptions", "DEBUG_VIEWS"]
