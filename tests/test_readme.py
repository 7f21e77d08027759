"""The README's example program runs and draws a lit, textured cube."""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
from PIL import Image

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_example_draws_a_cube(tmp_path):
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(code, "README.md example", "exec"), {})
    finally:
        os.chdir(cwd)
    img = np.asarray(Image.open(tmp_path / "cube.png"))
    assert img.shape == (240, 320, 3)
    centre = img[100:140, 140:180].reshape(-1, 3)
    assert len(np.unique(centre, axis=0)) > 2, "the cube's checker texture is visible in the middle"
    assert (img[5, 5] == np.floor(np.array([0.05, 0.05, 0.1]) * 255 + 0.5)).all(), "the clear colour"
