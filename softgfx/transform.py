"""Matrices as OpenGL and glm define them: column vectors (M @ v), right-handed, clip z in [-w, w].

All functions compute in float64 and return float32 (4, 4) arrays; compose with `@`.
"""
from __future__ import annotations

import math

import numpy as np


def _f32(m: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(m, dtype=np.float32)


def identity() -> np.ndarray:
    return np.eye(4, dtype=np.float32)


def perspective(fovy_radians: float, aspect: float, near: float, far: float) -> np.ndarray:
    """glm::perspective (right-handed, depth -1..1)."""
    if not (0.0 < fovy_radians < math.pi) or aspect <= 0 or not (0 < near < far):
        raise ValueError(f"perspective: need 0 < fovy < pi, aspect > 0, 0 < near < far; got "
                         f"fovy={fovy_radians}, aspect={aspect}, near={near}, far={far}")
    f = 1.0 / math.tan(fovy_radians / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return _f32(m)


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """glm::ortho (right-handed, depth -1..1)."""
    if right == left or top == bottom or far == near:
        raise ValueError("orthographic: the box must have a non-zero size on every axis")
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 3] = -(far + near) / (far - near)
    return _f32(m)


def look_at(eye, target, up) -> np.ndarray:
    """glm::lookAt: the view matrix of a camera at `eye` looking at `target`."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = target - eye
    if np.linalg.norm(f) == 0:
        raise ValueError("look_at: eye and target coincide")
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    if np.linalg.norm(s) == 0:
        raise ValueError("look_at: up is parallel to the viewing direction")
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[0, 3], m[1, 3], m[2, 3] = -s @ eye, -u @ eye, f @ eye
    return _f32(m)


def translate(x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return _f32(m)


def scale(x, y=None, z=None) -> np.ndarray:
    y = x if y is None else y
    z = x if z is None else z
    return _f32(np.diag([x, y, z, 1.0]))


def rotate(angle_radians: float, axis) -> np.ndarray:
    """glm::rotate: rotation by `angle` about `axis` (counter-clockwise looking down the axis)."""
    a = np.asarray(axis, dtype=np.float64)
    n = np.linalg.norm(a)
    if n == 0:
        raise ValueError("rotate: the axis must not be zero")
    x, y, z = a / n
    c, s = math.cos(angle_radians), math.sin(angle_radians)
    t = 1.0 - c
    m = np.eye(4)
    m[:3, :3] = [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                 [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                 [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]
    return _f32(m)


def rotate_x(a): return rotate(a, (1, 0, 0))
def rotate_y(a): return rotate(a, (0, 1, 0))
def rotate_z(a): return rotate(a, (0, 0, 1))


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """transpose(inverse(mat3(model))), as a float32 (3, 3)."""
    m3 = np.asarray(model, dtype=np.float64)[:3, :3]
    return _f32(np.linalg.inv(m3).T)
