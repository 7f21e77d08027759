"""Uniform dictionaries of the game's programs, from a camera and the scene figures."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from softgfx import transform as tf
from softgfx.noise import value_noise1

from . import scene as S
from .programs import surface


@dataclass
class Camera:
    view_proj: np.ndarray
    eye: tuple
    light_vp: np.ndarray
    light_dir: np.ndarray

    @staticmethod
    def game(width: int, height: int, eye=S.CAMERA_EYE, target=S.CAMERA_TARGET) -> "Camera":
        view = tf.look_at(eye, target, S.CAMERA_UP)
        proj = tf.perspective(S.FOV_Y, width / height, S.NEAR, S.FAR)
        light_view = tf.look_at(S.LIGHT_POSITION, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
        e = S.SHADOW_EXTENT
        light_vp = tf.compose(tf.orthographic(-e, e, -e, e, S.SHADOW_NEAR, S.SHADOW_FAR), light_view)
        light_dir = tf.normalize(S.LIGHT_POSITION)
        return Camera(tf.compose(proj, view), tuple(eye), light_vp, light_dir)


def surface_uniforms(cam: Camera, model, m: S.Material, maps: bool, shadows: bool,
                     debug: int = surface.DEBUG_NONE) -> dict:
    return {"mvp": tf.compose(cam.view_proj, model), "model": model, "normal_matrix": tf.normal_matrix(model),
            "light_mvp": tf.compose(cam.light_vp, model), "light_dir": cam.light_dir, "eye": cam.eye,
            "light_ambient": S.LIGHT_AMBIENT, "light_diffuse": S.LIGHT_DIFFUSE, "light_specular": S.LIGHT_SPECULAR,
            "ka": m.ambient, "kd": m.diffuse, "ks": m.specular, "shininess": m.shininess,
            "receive_shadow": float(shadows), "debug_view": float(debug), "has_specular_map": float(maps),
            "has_emissive_map": float(maps)}


def asteroid_uniforms(cam: Camera, model, alpha: float, desat: float) -> dict:
    m = S.ASTEROID_MATERIAL
    return {"mvp": tf.compose(cam.view_proj, model), "model": model, "normal_matrix": tf.normal_matrix(model),
            "light_dir": cam.light_dir, "eye": cam.eye, "light_ambient": S.LIGHT_AMBIENT,
            "light_diffuse": S.LIGHT_DIFFUSE, "light_specular": S.LIGHT_SPECULAR, "ka": m.ambient, "kd": m.diffuse,
            "ks": m.specular, "shininess": m.shininess, "desaturation": desat, "alpha": min(max(alpha, 0.0), 1.0)}


def sprite_uniforms(cam: Camera, model, tint=(1.0, 1.0, 1.0, 1.0), bright=(0.0, 0.0, 0.0, 0.0),
                    rect=(0.0, 0.0, 1.0, 1.0), far: bool = False) -> dict:
    return {"mvp": tf.compose(cam.view_proj, model), "uv_rect": rect, "tint": tint, "bright_tint": bright,
            "at_far_plane": 1.0 if far else 0.0}


def hologram_uniforms(cam: Camera, model, t: float) -> dict:
    """The flicker's lower bound and noise scale depend on time only: computed here, once a draw."""
    w = 1.0 - (1.0 if math.sin(2.0 * t) >= 0.2 else 0.0) * (1.0 if math.sin(0.5 * t) >= 0.01 else 0.0)
    return {"view_projection": cam.view_proj, "model": model, "normal_matrix": tf.normal_matrix(model),
            "eye": cam.eye, "time": t,
            "flicker_scale": float(value_noise1(np.float32(t * S.HOLO_FLICKER_SPEED * 100.0))),
            "flicker_min": 0.2365 * w}
