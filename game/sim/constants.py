"""The figures of the original SpaceFlight game that the simulation uses, as named constants.

Copied from the project's reference notes (sections "Ship, lasers, collisions, score" and
"Asteroids: pool, motion, procedural shape"). The original advanced its world once per rendered
frame and ran at about 20 fps, so its per-frame figures are converted to per-second rates with
ORIGINAL_FPS; our simulation then runs on a fixed 1/60 s step. Figures that the original leaves
open and that we chose ourselves are marked "ours".

Units: lengths in world units, angles in radians, times in seconds, rates per second.
"""

# --- clock -----------------------------------------------------------------------------------
TICK_RATE = 60                      # ours: simulation ticks per second (fixed step)
DT = 1.0 / TICK_RATE                # seconds per tick
ORIGINAL_FPS = 20.0                 # the frame rate the original ran at; converts its per-frame figures

# --- ship --------------------------------------------------------------------------------------
SHIP_START_X = 0.0                  # ship starts at (0, -4, 0)
SHIP_START_Y = -4.0
SHIP_Z = 0.0                        # the ship stays in the plane z = 0
SHIP_SPEED = 8.5                    # units/s in x and in y
SHIP_X_MIN = -7.5                   # x bounds
SHIP_X_MAX = 7.5
SHIP_Y_MIN = -5.5                   # y bounds
SHIP_Y_MAX = 3.7
SHIP_TILT_MAX = 0.3                 # W/S pitch and A/D roll head toward +-0.3 rad ...
SHIP_TILT_RATE = 1.0                # ... at 1 rad/s, and level off at the same rate when released
# The ship's bounding sphere as the write-up computes it, from our ship's hull at its scale 0.01,
# yawed by pi (game.assets.ship.hit_sphere; a test keeps these equal to it): centred on the hull's
# box, radius its mean radius. The original program's sphere was radius 2, 2.2 units from the ship.
SHIP_HIT_OFFSET_Y = 0.47            # ship bounding-sphere centre = ship position + (0, 0.47, -2.28)
SHIP_HIT_OFFSET_Z = -2.28
SHIP_HIT_RADIUS = 1.98              # ship bounding-sphere radius
SHIP_NOSE_OFFSET_Y = -0.14          # ours: lasers leave from the hull's nose, ship position +
SHIP_NOSE_OFFSET_Z = -6.07          # (0, -0.14, -6.07) (game.assets.ship.nose_position)
HULL_HITS = 3                       # ours (brief): ship hits that end a game

# --- lasers ------------------------------------------------------------------------------------
LASER_POOL_SIZE = 10                # pool of 10, fired round-robin
LASER_SPEED = 150.0                 # ours: units/s toward -Z
LASER_RETIRE_Z = -200.0             # ours: a laser beyond z = -200 goes back to its pool
LASER_HIT_RADIUS = 1.0              # laser hit: distance(asteroid, laser) < 1 + asteroid radius

# --- asteroids ---------------------------------------------------------------------------------
ASTEROID_POOL_SIZE = 4              # pool of 4
ASTEROID_SPAWN_X_MIN = -7.5         # spawn x in [-7.5, 7.5]
ASTEROID_SPAWN_X_MAX = 7.5
ASTEROID_SPAWN_Y_MIN = -4.5         # spawn y in [-4.5, 5.5]
ASTEROID_SPAWN_Y_MAX = 5.5
ASTEROID_SPAWN_Z = -160.0           # respawn depth
ASTEROID_FIRST_WAVE_Z = -141.0      # first wave staggered 35 apart from z = -141
ASTEROID_FIRST_WAVE_GAP = 35.0
ASTEROID_RETIRE_Z = 5.0             # recycled once past z = 5 (behind the camera)
ASTEROID_SPEED = 2.0 * ORIGINAL_FPS  # 2 units per frame at ~20 fps = 40 units/s toward +Z
ASTEROID_FADE_FAR_Z = -140.0        # alpha grows slowly while beyond (z < -140) ...
ASTEROID_FADE_RATE_FAR = 0.01 * ORIGINAL_FPS   # ... 0.01/frame = 0.2/s ...
ASTEROID_FADE_RATE_NEAR = 0.04 * ORIGINAL_FPS  # ... and 0.04/frame = 0.8/s nearer
ASTEROID_COLLIDE_MIN_ALPHA = 0.25   # ours: an asteroid collides once faded in to alpha >= 0.25
ASTEROID_SPIN_MIN = 0.0             # spin rates about X, Y, Z in [0, 1] rad/s
ASTEROID_SPIN_MAX = 1.0
ASTEROID_SCALE_K_MIN = 0.5          # scaleK in [0.5, 2.0]
ASTEROID_SCALE_K_MAX = 2.0
ASTEROID_AXIS_SCALE_MIN = 0.25      # per-axis scale in [0.25, 0.75] x scaleK
ASTEROID_AXIS_SCALE_MAX = 0.75
ASTEROID_P_MIN = 0.5                # shape terms p1..p4 in [0.5, 1.5]
ASTEROID_P_MAX = 1.5
ASTEROID_NOISE_K_MIN = 0.5          # noiseK in [0.5, 1.5]
ASTEROID_NOISE_K_MAX = 1.5
ASTEROID_DESAT_MIN = 0.1            # grey desaturation r in [0.1, 1.0]
ASTEROID_DESAT_MAX = 1.0
ASTEROID_RADIUS_FACTOR = 1.8        # bounding radius = 1.8 x scaleK x mean(per-axis scale)

# --- explosions and the hit flash --------------------------------------------------------------
EXPLOSION_POOL_SIZE = 8             # ours: at most 8 explosions at once
EXPLOSION_FRAMES = 64               # 64-frame animated texture ...
EXPLOSION_FRAME_RATE = 2.0 * ORIGINAL_FPS  # ... advancing 2 frames per rendered frame = 40 frames/s
EXPLOSION_SCALE_FACTOR = 3.0        # quad scaled 3 x scaleK
FLASH_DURATION = 16.0 / ORIGINAL_FPS  # red vignette for 16 frames = 0.8 s, fading out linearly
