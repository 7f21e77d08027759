"""Matrices as OpenGL and glm define them: column vectors (M v), right-handed, clip z in [-w, w].

All functions compute in float64 and return float32 (4, 4) arrays; compose them with `compose`.

Deterministic on any CPU: no BLAS or LAPACK. numpy's `@` on float32 matrices calls OpenBLAS,
whose kernel is picked for the CPU at run time (on this machine a chain of fused multiply-adds),
so the same product can differ in the last bit from one CPU to another, and with it where a
vertex snaps. Here a product entry sums its four float64 products in a fixed order and is rounded
once to float32 (a numba kernel without fastmath: nothing is fused or reordered); lengths and
the normal matrix's inverse are written out the same way.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


_F32 = np.dtype(np.float32)
_IDENTITY = np.eye(4, dtype=np.float32)
_IDENTITY.flags.writeable = False


def _f32(m: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(m, dtype=np.float32)


@njit(cache=True, error_model="numpy")
def _product(a, b):
    """a b for float32 (4, 4) a and b: each entry is the float64 sum of its four products, in
    order k = 0..3, rounded once to float32."""
    out = np.empty((4, 4), np.float32)
    for i in range(4):
        for j in range(4):
            acc = np.float64(a[i, 0]) * np.float64(b[0, j])
            acc = acc + np.float64(a[i, 1]) * np.float64(b[1, j])
            acc = acc + np.float64(a[i, 2]) * np.float64(b[2, j])
            acc = acc + np.float64(a[i, 3]) * np.float64(b[3, j])
            out[i, j] = np.float32(acc)
    return out


@njit(cache=True, error_model="numpy")
def _chain(stack):
    """stack[0] stack[1] ... stack[k-1] for a float32 (k, 4, 4) stack, k >= 2, left to right:
    exactly the products `_product` makes one call at a time (each rounded to float32)."""
    out = _product(stack[0], stack[1])
    for k in range(2, stack.shape[0]):
        out = _product(out, stack[k])
    return out


def _mat4(m, what="matrix") -> np.ndarray:
    if type(m) is np.ndarray and m.dtype == _F32 and m.shape == (4, 4) and m.flags.c_contiguous:
        return m
    m = np.ascontiguousarray(m, dtype=np.float32)
    if m.shape != (4, 4):
        raise ValueError(f"{what} must be 4x4, got shape {m.shape}")
    return m


def compose(*matrices) -> np.ndarray:
    """The product m0 m1 ... mn of 4x4 matrices (what `m0 @ m1 @ ... @ mn` means, evaluated left
    to right), as float32 (4, 4); the same bits on any CPU (see the module docstring). A chain of
    three or more is multiplied in one kernel call (a call costs more than its 64 products)."""
    n = len(matrices)
    if n == 0:
        return identity()
    if n == 1:
        return _mat4(matrices[0]).copy()
    if n == 2:
        return _product(_mat4(matrices[0]), _mat4(matrices[1]))
    stack = np.empty((n, 4, 4), np.float32)
    for k, m in enumerate(matrices):
        stack[k] = _mat4(m)
    return _chain(stack)


def transform_point(m, p) -> tuple[float, float, float, float]:
    """m (x, y, z, 1) in float64, as four floats summed in a fixed order."""
    m = np.asarray(m, dtype=np.float64)
    x, y, z = (float(v) for v in p)
    return tuple(float(m[r, 0]) * x + float(m[r, 1]) * y + float(m[r, 2]) * z + float(m[r, 3])
                 for r in range(4))


def length(v) -> float:
    """The Euclidean length of a vector, its squares summed in order (no BLAS dot product)."""
    total = 0.0
    for c in v:
        c = float(c)
        total += c * c
    return math.sqrt(total)


def normalize(v) -> np.ndarray:
    """v / length(v) as float64; ValueError for a zero or non-finite vector."""
    n = length(v)
    if not (n > 0.0 and math.isfinite(n)):
        raise ValueError(f"cannot normalize a vector of length {n}")
    return np.asarray(v, dtype=np.float64) / n


def _dot3(a, b) -> float:
    return float(a[0]) * float(b[0]) + float(a[1]) * float(b[1]) + float(a[2]) * float(b[2])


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
    if length(f) == 0:
        raise ValueError("look_at: eye and target coincide")
    f /= length(f)
    s = np.cross(f, up)
    if length(s) == 0:
        raise ValueError("look_at: up is parallel to the viewing direction")
    s /= length(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[0, 3], m[1, 3], m[2, 3] = -_dot3(s, eye), -_dot3(u, eye), _dot3(f, eye)
    return _f32(m)


# The builders below fill a copy of the identity: each entry, computed as a Python float (float64),
# is rounded once to float32 by the assignment, as np.array(..., np.float32) would round it.

def translate(x, y, z) -> np.ndarray:
    m = _IDENTITY.copy()
    m[0, 3] = float(x)
    m[1, 3] = float(y)
    m[2, 3] = float(z)
    return m


def scale(x, y=None, z=None) -> np.ndarray:
    y = x if y is None else y
    z = x if z is None else z
    m = _IDENTITY.copy()
    m[0, 0] = float(x)
    m[1, 1] = float(y)
    m[2, 2] = float(z)
    return m


def rotate(angle_radians: float, axis) -> np.ndarray:
    """glm::rotate: rotation by `angle` about `axis` (counter-clockwise looking down the axis)."""
    a = np.asarray(axis, dtype=np.float64)
    n = length(a)
    if n == 0:
        raise ValueError("rotate: the axis must not be zero")
    x, y, z = (float(c) / n for c in a)
    return _rotate_unit(angle_radians, x, y, z)


def _rotate_unit(angle_radians: float, x: float, y: float, z: float) -> np.ndarray:
    """`rotate` about the unit axis (x, y, z): each entry computed in float64, rounded once."""
    c, s = math.cos(angle_radians), math.sin(angle_radians)
    t = 1.0 - c
    m = _IDENTITY.copy()
    m[0, 0], m[0, 1], m[0, 2] = t * x * x + c, t * x * y - s * z, t * x * z + s * y
    m[1, 0], m[1, 1], m[1, 2] = t * x * y + s * z, t * y * y + c, t * y * z - s * x
    m[2, 0], m[2, 1], m[2, 2] = t * x * z - s * y, t * y * z + s * x, t * z * z + c
    return m


def rotate_x(a): return _rotate_unit(a, 1.0, 0.0, 0.0)   # rotate(a, (1, 0, 0)): the axis is already unit
def rotate_y(a): return _rotate_unit(a, 0.0, 1.0, 0.0)
def rotate_z(a): return _rotate_unit(a, 0.0, 0.0, 1.0)


_AXES = {"x": 0, "y": 1, "z": 2}


def trs(position, rotations=(), scale_xyz=(1.0, 1.0, 1.0)) -> np.ndarray:
    """A model matrix: compose(translate(*position), rotate_<axis>(angle) for each (axis, angle)
    of `rotations` (at most three; axis 'x', 'y' or 'z'), scale(*scale_xyz)), the same bits, in
    one kernel call instead of a Python call per factor and a product chain (a scene builds
    several of these a frame)."""
    if len(rotations) > 3:
        raise ValueError(f"trs takes at most three rotations, got {len(rotations)}")
    codes = [-1, -1, -1]
    angles = [0.0, 0.0, 0.0]
    for k, (axis, angle) in enumerate(rotations):
        if axis not in _AXES:
            raise ValueError(f"trs: a rotation axis is 'x', 'y' or 'z', got {axis!r}")
        codes[k] = _AXES[axis]
        angles[k] = float(angle)
    px, py, pz = position
    sx, sy, sz = scale_xyz
    return _trs(float(px), float(py), float(pz), codes[0], angles[0], codes[1], angles[1], codes[2], angles[2],
                float(sx), float(sy), float(sz))


@njit(cache=True, error_model="numpy")
def _rotation_about(code, angle):
    """_rotate_unit about axis `code` (0: x, 1: y, 2: z): the same float64 expressions, rounded once."""
    x = 1.0 if code == 0 else 0.0
    y = 1.0 if code == 1 else 0.0
    z = 1.0 if code == 2 else 0.0
    c = math.cos(angle)
    s = math.sin(angle)
    t = 1.0 - c
    m = np.zeros((4, 4), np.float32)
    m[0, 0], m[0, 1], m[0, 2] = t * x * x + c, t * x * y - s * z, t * x * z + s * y
    m[1, 0], m[1, 1], m[1, 2] = t * x * y + s * z, t * y * y + c, t * y * z - s * x
    m[2, 0], m[2, 1], m[2, 2] = t * x * z - s * y, t * y * z + s * x, t * z * z + c
    m[3, 3] = 1.0
    return m


@njit(cache=True, error_model="numpy")
def _trs(px, py, pz, code0, angle0, code1, angle1, code2, angle2, sx, sy, sz):
    """The product chain of `trs`, left to right, each product rounded to float32 (as `_chain`)."""
    out = np.zeros((4, 4), np.float32)
    for i in range(4):
        out[i, i] = 1.0
    out[0, 3] = px
    out[1, 3] = py
    out[2, 3] = pz
    codes = (code0, code1, code2)
    angles = (angle0, angle1, angle2)
    for k in range(3):
        if codes[k] >= 0:
            out = _product(out, _rotation_about(codes[k], angles[k]))
    scaling = np.zeros((4, 4), np.float32)
    scaling[0, 0] = sx
    scaling[1, 1] = sy
    scaling[2, 2] = sz
    scaling[3, 3] = 1.0
    return _product(out, scaling)


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """transpose(inverse(mat3(model))), as a float32 (3, 3): the cofactors of mat3(model) over its
    determinant, in float64. ValueError if mat3(model) is singular (or not finite)."""
    m = np.asarray(model)
    if m.ndim != 2 or m.shape[0] < 3 or m.shape[1] < 3:
        raise ValueError(f"normal_matrix needs a 3x3 or 4x4 matrix, got shape {m.shape}")
    if m.dtype != np.float64 or not m.flags.c_contiguous:   # (float32 and float64 widen exactly)
        m = np.ascontiguousarray(m, dtype=np.float64)
    out, det = _normal_matrix(m)
    if not (det != 0.0 and math.isfinite(det)):
        raise ValueError(f"normal_matrix: the model's 3x3 part is singular (determinant {det})")
    return out


@njit(cache=True, error_model="numpy")
def _normal_matrix(m):
    """(cofactors / determinant as float32 (3, 3), determinant): float64 expressions, one kernel
    call instead of Python float arithmetic (a scene builds several of these a frame)."""
    a, b, c = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, i = m[2, 0], m[2, 1], m[2, 2]
    cof = ((e * i - f * h, f * g - d * i, d * h - e * g),
           (c * h - b * i, a * i - c * g, b * g - a * h),
           (b * f - c * e, c * d - a * f, a * e - b * d))
    det = a * cof[0][0] + b * cof[0][1] + c * cof[0][2]
    out = np.empty((3, 3), np.float32)
    for r in range(3):
        for k in range(3):
            out[r, k] = cof[r][k] / det
    return out, det
