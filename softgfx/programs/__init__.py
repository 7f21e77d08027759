"""Shader programs shipped with softgfx: each module holds one program's two kernels and its Program."""
