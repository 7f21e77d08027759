"""The original program's fixed scene figures (camera, light, materials, object placement).

Every number here is from REFERENCE.md (the original program's source); where we deviate, the
comment says why.
"""
from __future__ import annotations

import math

import numpy as np

# Camera: at (0, 1, 15) looking at the origin, +Y up, vertical FOV 45 degrees, near 0.1, far 215.
CAMERA_EYE = (0.0, 1.0, 15.0)
CAMERA_TARGET = (0.0, 0.0, 0.0)
CAMERA_UP = (0.0, 1.0, 0.0)
FOV_Y = math.radians(45.0)
NEAR, FAR = 0.1, 215.0

# One directional light: a sun at (46, 77, 86) shining toward the origin.
LIGHT_POSITION = (46.0, 77.0, 86.0)
LIGHT_COLOR = np.array([1.0, 1.0, 0.95])
LIGHT_DIFFUSE = 0.8 * LIGHT_COLOR
LIGHT_AMBIENT = 0.4 * LIGHT_DIFFUSE
LIGHT_SPECULAR = np.array([1.0, 1.0, 1.0])

# Shadow map: 1024^2, orthographic light frustum x, y in [-10, 10], near 50, far 275.
SHADOW_SIZE = 1024
SHADOW_EXTENT = 10.0
SHADOW_NEAR, SHADOW_FAR = 50.0, 275.0


class Material:
    def __init__(self, ambient, diffuse, specular, shininess):
        self.ambient, self.diffuse, self.specular, self.shininess = ambient, diffuse, specular, shininess


SHIP_MATERIAL = Material(0.3, 0.74, 0.6, 300.0)
GROUND_MATERIAL = Material(0.45, 0.84, 0.2, 300.0)
ASTEROID_MATERIAL = Material(0.3, 0.84, 0.3, 22.0)  # the shader halves the ambient again

# Ship: scale 0.01 of its model units, yawed by pi so it faces away from the camera.
SHIP_SCALE = 0.01
SHIP_YAW = math.pi

# Ground: a box scaled (40, 10, 40), rotated 0.1 rad about X, moved to (0, -11, 4). The original's
# cube is [-0.5, 0.5]^3 and ours is [-1, 1]^3, hence the halves: the top face then lies about 2 units
# under the ship's start (y = -4) and its far edge makes the horizon, as in the original's screenshots.
GROUND_SCALE = (20.0, 5.0, 20.0)
GROUND_TILT = 0.1
GROUND_POSITION = (0.0, -11.0, 4.0)
GROUND_UV_REPEAT = 2.0   # the moon texture tiles this many times across a face

# Sky: a textured quad far behind the field at z = -140, drawn first, then depth is cleared. The
# original scaled its quad by 20.5; our quad is [-1, 1]^2, so it is scaled to cover the whole view
# at that distance (155 units from the eye: half height 155 tan(22.5 deg) = 64.2).
SKY_Z = -140.0
SKY_HALF_HEIGHT = 70.0

# Hologram: the bust at (-8.5, -3.9, 0), scale 1.5, spinning about Y at 1 rad/s; the score digits at
# (-9, -1.5, 0) and (-8, -1.5, 0), scale 1.5.
HOLOGRAM_POSITION = (-8.5, -3.9, 0.0)
HOLOGRAM_SCALE = 1.5
HOLOGRAM_SPIN = 1.0
DIGIT_POSITIONS = ((-9.0, -1.5, 0.0), (-8.0, -1.5, 0.0))
DIGIT_SCALE = 1.5

# Hologram material constants.
HOLO_GLITCH_SPEED = 8.0
HOLO_GLITCH_INTENSITY = 1.0
HOLO_BAR_DISTANCE = 10.0
HOLO_ALPHA = 0.8
HOLO_FLICKER_SPEED = 1.5
HOLO_RIM_POWER = 1.0
HOLO_GLOW_SPEED = 1.0
HOLO_GLOW_DISTANCE = 0.2
HOLO_RIM_COLOR = (0.5, 0.8, 1.0, 1.0)
HOLO_MAIN_COLOR = (0.3, 0.5, 1.0, 1.0)
HOLO_BLOOM = 0.35

# Lasers: white core, red bloom. The bolt mesh is 2 units long along z.
LASER_COLOR = (1.0, 1.0, 1.0, 1.0)
LASER_BLOOM = (1.0, 0.0, 0.0, 1.0)
LASER_SCALE = (3.0, 3.0, 1.0)  # a bolt 0.36 thick and 2 long: visible at the far end of the field

# Explosions: camera-facing quads scaled 3 x scaleK (world.exp_scale), 64 sprite frames.
EXPLOSION_FRAMES = 64
EXPLOSION_BLOOM = 0.6

# Crosshair: a cyan quad ahead of the ship.
CROSSHAIR_OFFSET = (0.0, 0.6, -9.0)
CROSSHAIR_SIZE = 0.45
CROSSHAIR_BLOOM = 0.25
