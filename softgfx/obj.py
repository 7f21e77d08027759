"""Wavefront OBJ + MTL loading: triangle meshes with their materials and textures.

``load_obj(path)`` returns one ``ObjPart`` per material: a ``MeshData`` (positions, normals, UVs,
tangents, triangle indices) and the ``ObjMaterial`` its faces use. What is supported and why:

- ``v``, ``vt``, ``vn`` and ``f`` with corners ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn``, 1-based
  or negative (relative: -1 is the latest vertex); polygons are fan-triangulated in file order,
  which keeps their winding. Vertices are shared between triangles of one part when all three
  indices agree, in order of first use.
- Missing normals become smooth (area-weighted) normals of the positions, so a UV seam does not
  crease the shading; missing UVs are 0; tangents come from ``MeshData.build``.
- ``usemtl`` switches material; faces of one material anywhere in the file make one part.
  ``mtllib`` may name several files, relative to the OBJ file. ``o``, ``g``, ``s`` and other
  grouping or free-form statements are ignored.
- MTL: ``Ka Kd Ks Ke Ns d Tr illum`` and the maps ``map_Kd map_Ks map_Ke`` and ``map_Bump`` /
  ``bump`` / ``norm`` (taken as a tangent-space normal map, as game assets use them). Texture
  options such as ``-bm 1.0`` or ``-s 1 1 1`` before the file name are parsed; ``-bm`` is kept.
  Texture files are relative to the MTL file, read with Pillow into float32 [0, 1] arrays, flipped
  so row 0 is v = 0 (what GL expects as the first row uploaded).

Errors: a malformed file (a bad number, an index of 0 or out of range, a face with fewer than
three corners, ...) raises ``ObjError`` naming the file and line. Problems that still leave a
usable model warn (``ObjWarning``, one line: the file and line, what is missing, what is used
instead) and carry on: a map whose file is missing or unreadable is left out (``None``), so the
material's scalar stands in for it as in other OBJ loaders (``Kd``, ``Ks``, ``Ke``: absent means
black, no emission; a missing normal map means the flat normal); a missing material library
gives default materials.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from softgfx.mesh import MeshData, smooth_normals

__all__ = ["ObjError", "ObjWarning", "ObjMaterial", "ObjPart", "load_obj", "load_mtl",
           "load_texture_file"]

_F32 = np.float32

# Statements that carry no geometry we use; skipped without a warning.
_IGNORED_OBJ = {"o", "g", "s", "l", "p", "mg", "lod", "usemap", "maplib", "shadow_obj",
                "trace_obj", "bevel", "c_interp", "d_interp", "vp", "cstype", "deg", "bmat",
                "step", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end",
                "con", "call", "csh", "ctech", "stech"}
_IGNORED_MTL = {"Tf", "Ni", "sharpness", "disp", "decal", "refl", "Pr", "Pm", "Ps", "Pc", "Pcr",
                "aniso", "anisor"}
# Texture options and how many arguments each takes ((low, high) for a variable count).
_TEXTURE_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                    "-imfchan": 1, "-mm": 2, "-texres": 1, "-type": 1,
                    "-o": (1, 3), "-s": (1, 3), "-t": (1, 3)}
# Which map slot each MTL keyword fills.
_MAP_SLOTS = {"map_Kd": "map_Kd", "map_Ks": "map_Ks", "map_Ke": "map_Ke", "map_Bump": "map_Bump",
              "map_bump": "map_Bump", "bump": "map_Bump", "norm": "map_Bump"}
# The scalar that stands in for each map when its file cannot be read (None: the flat normal).
_MAP_SCALARS = {"map_Kd": "Kd", "map_Ks": "Ks", "map_Ke": "Ke", "map_Bump": None}


class ObjError(ValueError):
    """A malformed OBJ or MTL file; ``path`` and ``line`` (1-based) say where."""

    def __init__(self, path, line: int, message: str):
        self.path = str(path)
        self.line = line
        super().__init__(f"{self.path}:{line}: {message}")


class ObjWarning(UserWarning):
    """Something in an OBJ/MTL could not be used and was replaced by a default."""


def _grey(value: float) -> np.ndarray:
    return np.full(3, value, _F32)


@dataclass
class ObjMaterial:
    """An MTL material. Colours are float32 (3,) arrays; maps are float32 (H, W, C), or None when
    the material names none or its file could not be read (its scalar colour stands in).

    Defaults (for an unknown or missing material) are a plain matte grey: Ka 0.2, Kd 0.8, no
    specular or emission, opaque. ``map_Bump`` is the normal map (from map_Bump, bump or norm),
    ``bump_multiplier`` its ``-bm`` option. ``map_files`` records the file each map statement
    named, read or not.
    """

    name: str = "default"
    Ka: np.ndarray = field(default_factory=lambda: _grey(0.2))
    Kd: np.ndarray = field(default_factory=lambda: _grey(0.8))
    Ks: np.ndarray = field(default_factory=lambda: _grey(0.0))
    Ke: np.ndarray = field(default_factory=lambda: _grey(0.0))
    Ns: float = 0.0
    d: float = 1.0
    illum: int = 2
    map_Kd: np.ndarray | None = None
    map_Ks: np.ndarray | None = None
    map_Ke: np.ndarray | None = None
    map_Bump: np.ndarray | None = None
    bump_multiplier: float = 1.0
    map_files: dict[str, Path] = field(default_factory=dict)


@dataclass
class ObjPart:
    """The triangles of one material: ``name`` is the material's name ('default' without one)."""

    name: str
    mesh: MeshData
    material: ObjMaterial


# --------------------------------------------------------------------------------------------
# Reading text
# --------------------------------------------------------------------------------------------

def _statements(path: Path):
    """(line number, tokens) of each statement: comments dropped, '\\' continuations joined.

    Lines end with LF or CRLF; a UTF-8 byte order mark is skipped; undecodable bytes survive as
    surrogate escapes (so file names round-trip to the file system).
    """
    text = path.read_bytes().decode("utf-8", errors="surrogateescape")
    if text.startswith("\ufeff"):
        text = text[1:]
    pending, start = "", 0
    for number, raw in enumerate(text.split("\n"), 1):
        line = raw.rstrip("\r").split("#", 1)[0].rstrip()
        if not pending:
            start = number
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        line, pending = pending + line, ""
        tokens = line.split()
        if tokens:
            yield start, tokens
    if pending.split():
        yield start, pending.split()


def _floats(path, line, keyword, tokens, low: int, high: int) -> list[float]:
    if not low <= len(tokens) <= high:
        want = str(low) if low == high else f"{low} to {high}"
        plural = "s" if high > 1 else ""
        raise ObjError(path, line, f"'{keyword}' needs {want} number{plural}, got {len(tokens)}")
    values = []
    for token in tokens:
        try:
            value = float(token)
        except ValueError:
            raise ObjError(path, line, f"'{keyword}': {token!r} is not a number") from None
        if not math.isfinite(value):
            raise ObjError(path, line, f"'{keyword}': {token!r} is not a finite number")
        values.append(value)
    return values


# --------------------------------------------------------------------------------------------
# Textures
# --------------------------------------------------------------------------------------------

def load_texture_file(path) -> np.ndarray:
    """An image file as float32 (H, W, 3 or 4) in [0, 1], flipped so row 0 is v = 0.

    RGBA when the image has transparency, RGB otherwise (grey images are replicated to RGB);
    16-bit images keep their precision. Raises OSError (or Pillow's errors) if it cannot be read.
    """
    from PIL import Image

    with Image.open(path) as image:
        image.load()
        if image.mode.startswith("I") or image.mode == "F":
            grey = np.asarray(image, dtype=np.float64)
            if image.mode != "F":
                grey = grey / 65535.0
            rgb = np.repeat(np.clip(grey, 0.0, 1.0)[:, :, None], 3, axis=2)
            array = rgb.astype(_F32)
        else:
            has_alpha = image.mode in ("RGBA", "LA", "PA", "RGBa", "La") or (
                image.mode == "P" and "transparency" in image.info)
            converted = image.convert("RGBA" if has_alpha else "RGB")
            array = np.asarray(converted, dtype=_F32) / _F32(255.0)
    return np.ascontiguousarray(array[::-1])


def _parse_texture_statement(path, line, keyword, tokens):
    """(file name, -bm multiplier) from a map statement's tokens: options, then the file name."""
    bump = 1.0
    i = 0
    while i < len(tokens) - 1 and tokens[i].startswith("-"):
        option = tokens[i]
        count = _TEXTURE_OPTIONS.get(option)
        if count is None:
            warnings.warn(f"{path}:{line}: unknown texture option {option!r} ignored",
                          ObjWarning, stacklevel=4)
            i += 1
            continue
        low, high = count if isinstance(count, tuple) else (count, count)
        args = []
        j = i + 1
        while len(args) < high and j < len(tokens) - 1:
            if len(args) >= low:
                try:
                    float(tokens[j])
                except ValueError:
                    break
            args.append(tokens[j])
            j += 1
        if len(args) < low:
            raise ObjError(path, line, f"'{keyword}': option {option} needs {low} argument(s)"
                                       " before the file name")
        if option == "-bm":
            bump = _floats(path, line, f"{keyword} -bm", args, 1, 1)[0]
        elif option in ("-o", "-s", "-t", "-mm", "-boost", "-texres"):
            _floats(path, line, f"{keyword} {option}", args, low, high)
        i = j
    if i >= len(tokens) or (i == len(tokens) - 1 and tokens[i] in _TEXTURE_OPTIONS):
        raise ObjError(path, line, f"'{keyword}' has no file name")
    return " ".join(tokens[i:]), bump


class _TextureLoader:
    """Loads each texture file once per load_obj call: (image, None), or (None, why it failed)."""

    def __init__(self):
        self._images: dict[Path, tuple[np.ndarray | None, str | None]] = {}

    def get(self, file: Path) -> tuple[np.ndarray | None, str | None]:
        if file not in self._images:
            try:
                self._images[file] = (load_texture_file(file), None)
            except FileNotFoundError:
                self._images[file] = (None, "not found")
            except Exception as error:  # corrupt or unsupported image: the same fallback
                self._images[file] = (None, f"unreadable ({error})")
        return self._images[file]


def _stand_in(material: "ObjMaterial", slot: str) -> str:
    """What replaces a map that could not be read, in words (for its warning)."""
    scalar = _MAP_SCALARS[slot]
    if scalar is None:
        return "a flat normal map"
    value = ", ".join(f"{float(c):g}" for c in getattr(material, scalar))
    return f"{scalar} ({value})" + (": no emission" if scalar == "Ke" and not getattr(material, scalar).any()
                                    else "")


def _warn_missing_maps(material: "ObjMaterial | None", missing: list) -> None:
    """One warning per map of the material whose file could not be read, naming its stand-in."""
    for where, keyword, slot, file, why in missing:
        warnings.warn(f"{where}: {keyword} {str(file)!r} {why}; using {_stand_in(material, slot)}",
                      ObjWarning, stacklevel=4)
    missing.clear()


# --------------------------------------------------------------------------------------------
# MTL
# --------------------------------------------------------------------------------------------

def _colour(path, line, keyword, tokens) -> np.ndarray:
    if tokens and tokens[0] in ("spectral", "xyz"):
        raise ObjError(path, line, f"'{keyword} {tokens[0]}' colours are not supported")
    values = _floats(path, line, keyword, tokens, 1, 3)
    if len(values) == 2:
        raise ObjError(path, line, f"'{keyword}' needs 1 or 3 numbers, got 2")
    return np.array(values * 3 if len(values) == 1 else values, _F32)


def load_mtl(path, textures: _TextureLoader | None = None) -> dict[str, ObjMaterial]:
    """The materials of one MTL file by name (a later definition of a name replaces an earlier)."""
    path = Path(path)
    textures = textures or _TextureLoader()
    materials: dict[str, ObjMaterial] = {}
    current: ObjMaterial | None = None
    missing: list = []   # the current material's unreadable maps, warned once it is complete
    for line, tokens in _statements(path):
        keyword, args = tokens[0], tokens[1:]
        if keyword == "newmtl":
            if not args:
                raise ObjError(path, line, "'newmtl' needs a name")
            _warn_missing_maps(current, missing)
            current = ObjMaterial(name=" ".join(args))
            materials[current.name] = current
            continue
        if keyword in _IGNORED_MTL or (keyword.startswith("map_") and keyword not in _MAP_SLOTS):
            continue  # maps and properties this renderer has no use for
        if current is None:
            raise ObjError(path, line, f"'{keyword}' before any 'newmtl'")
        if keyword in ("Ka", "Kd", "Ks", "Ke"):
            setattr(current, keyword, _colour(path, line, keyword, args))
        elif keyword == "Ns":
            current.Ns = _floats(path, line, keyword, args, 1, 1)[0]
        elif keyword == "d":
            if args[:1] == ["-halo"]:
                args = args[1:]
            current.d = _floats(path, line, keyword, args, 1, 1)[0]
        elif keyword == "Tr":
            current.d = 1.0 - _floats(path, line, keyword, args, 1, 1)[0]
        elif keyword == "illum":
            value = _floats(path, line, keyword, args, 1, 1)[0]
            if value != int(value):
                raise ObjError(path, line, f"'illum' must be an integer, got {args[0]!r}")
            current.illum = int(value)
        elif keyword in _MAP_SLOTS:
            name, bump = _parse_texture_statement(path, line, keyword, args)
            slot = _MAP_SLOTS[keyword]
            file = Path(name.replace("\\", "/"))
            if not file.is_absolute():
                file = path.parent / file
            image, why = textures.get(file)
            setattr(current, slot, image)
            current.map_files[slot] = file
            if why is not None:
                missing.append((f"{path}:{line}", keyword, slot, file, why))
            if slot == "map_Bump":
                current.bump_multiplier = bump
        # Any other statement (vendor extensions) is ignored.
    _warn_missing_maps(current, missing)
    return materials


# --------------------------------------------------------------------------------------------
# OBJ
# --------------------------------------------------------------------------------------------

def _corner(path, line, token: str, counts: tuple[int, int, int]) -> tuple[int, int, int]:
    """0-based (v, vt, vn) of a face corner, -1 where absent; negative indices resolved."""
    fields = token.split("/")
    if len(fields) > 3 or not fields[0] or (len(fields) == 2 and not fields[1]):
        raise ObjError(path, line, f"bad face corner {token!r} (want v, v/vt, v//vn or v/vt/vn)")
    if len(fields) == 3 and not fields[2]:
        raise ObjError(path, line, f"bad face corner {token!r}: empty normal index")
    out = []
    for k, text in enumerate(fields):
        if not text:
            out.append(-1)
            continue
        try:
            index = int(text)
        except ValueError:
            raise ObjError(path, line, f"bad index {text!r} in face corner {token!r}") from None
        if index == 0:
            raise ObjError(path, line, f"index 0 in face corner {token!r} (indices start at 1)")
        if index < 0:
            index += counts[k]
            if index < 0:
                what = ("vertex", "texture coordinate", "normal")[k]
                raise ObjError(path, line, f"relative {what} index {text} in {token!r} reaches "
                                           f"before the first one ({counts[k]} defined so far)")
        else:
            index -= 1
        out.append(index)
    while len(out) < 3:
        out.append(-1)
    return out[0], out[1], out[2]


def _normalize_or(vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    length = np.sqrt((vectors * vectors).sum(axis=1, keepdims=True))
    ok = length > 1e-20
    return np.where(ok, vectors / np.where(ok, length, 1.0), fallback)


def _first_use_unique(corners: np.ndarray):
    """Unique corner rows in order of first use, and for each input row its unique row's index."""
    unique, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return unique[order], rank[inverse.reshape(-1)]


def load_obj(path, strict: bool = False) -> list[ObjPart]:
    """The parts of an OBJ file, one per material in order of first use (see the module doc).

    With ``strict``, a ``usemtl`` naming a material that no material library defines is an
    ObjError; without it (and always when a library file is missing) it warns and uses a default
    material of that name. Raises ObjError for a malformed file, FileNotFoundError if the OBJ
    file itself is missing.
    """
    path = Path(path)
    positions: list[list[float]] = []
    texcoords: list[list[float]] = []
    normals: list[list[float]] = []
    # Per material (None = no usemtl yet): triangle corners (v, vt, vn) and their line numbers.
    groups: dict[str | None, tuple[list, list]] = {}
    usemtl_line: dict[str, int] = {}
    current: str | None = None
    materials: dict[str, ObjMaterial] = {}
    library_missing = False
    textures = _TextureLoader()
    unknown_seen: set[str] = set()

    for line, tokens in _statements(path):
        keyword, args = tokens[0], tokens[1:]
        if keyword == "v":
            positions.append(_floats(path, line, "v", args, 3, 7)[:3])
        elif keyword == "vt":
            uv = _floats(path, line, "vt", args, 1, 3)
            texcoords.append([uv[0], uv[1] if len(uv) > 1 else 0.0])
        elif keyword == "vn":
            normals.append(_floats(path, line, "vn", args, 3, 3))
        elif keyword == "f":
            if len(args) < 3:
                raise ObjError(path, line, f"a face needs at least 3 corners, got {len(args)}")
            counts = (len(positions), len(texcoords), len(normals))
            corners = [_corner(path, line, token, counts) for token in args]
            tri, lines = groups.setdefault(current, ([], []))
            first = corners[0]
            for k in range(1, len(corners) - 1):
                tri.extend((first, corners[k], corners[k + 1]))
            lines.extend([line] * (3 * (len(corners) - 2)))
        elif keyword == "usemtl":
            if not args:
                raise ObjError(path, line, "'usemtl' needs a material name")
            current = " ".join(args)
            usemtl_line.setdefault(current, line)
        elif keyword == "mtllib":
            if not args:
                raise ObjError(path, line, "'mtllib' needs a file name")
            whole = path.parent / " ".join(args).replace("\\", "/")
            names = [whole] if whole.is_file() else [path.parent / a.replace("\\", "/")
                                                     for a in args]
            for library in names:
                try:
                    materials.update(load_mtl(library, textures))
                except (FileNotFoundError, IsADirectoryError, PermissionError) as error:
                    library_missing = True
                    warnings.warn(f"{path}:{line}: material library {str(library)!r} cannot be "
                                  f"read ({error.strerror}); its materials get defaults",
                                  ObjWarning, stacklevel=2)
        elif keyword in _IGNORED_OBJ:
            pass
        elif keyword not in unknown_seen:
            unknown_seen.add(keyword)
            warnings.warn(f"{path}:{line}: unknown statement {keyword!r} ignored", ObjWarning,
                          stacklevel=2)

    if not groups:
        return []
    all_positions = np.array(positions, np.float64).reshape(-1, 3)
    all_uvs = np.array(texcoords, np.float64).reshape(-1, 2)
    all_normals = np.array(normals, np.float64).reshape(-1, 3)
    limits = np.array([len(all_positions), len(all_uvs), len(all_normals)])
    arrays = {}
    for name, (tri, lines) in groups.items():
        corners = np.array(tri, np.int64).reshape(-1, 3)
        bad = corners >= limits
        if bad.any():
            row, col = np.argwhere(bad)[0]
            what = ("vertex", "texture coordinate", "normal")[col]
            raise ObjError(path, lines[row], f"{what} index {corners[row, col] + 1} out of range "
                                             f"({limits[col]} defined)")
        arrays[name] = corners

    # Smooth normals per position over every triangle of the file, for corners without one
    # (also for given normals of zero length, which have no direction to keep).
    zero_normals = (np.abs(all_normals) < 1e-20).all(axis=1)
    need_smooth = any((c[:, 2] < 0).any() or zero_normals[c[c[:, 2] >= 0, 2]].any()
                      for c in arrays.values())
    if need_smooth:
        every = np.concatenate([c[:, 0] for c in arrays.values()]).reshape(-1, 3)
        position_normals = smooth_normals(all_positions.astype(_F32), every).astype(np.float64)
    parts = []
    for name, corners in arrays.items():
        unique, inverse = _first_use_unique(corners)
        vi, ti, ni = unique[:, 0], unique[:, 1], unique[:, 2]
        p = all_positions[vi]
        uv = np.zeros((len(vi), 2))
        has_uv = ti >= 0
        uv[has_uv] = all_uvs[ti[has_uv]]
        n = position_normals[vi] if need_smooth else np.zeros((len(vi), 3))
        has_n = ni >= 0
        n[has_n] = _normalize_or(all_normals[ni[has_n]], n[has_n])
        mesh = MeshData.build(p, inverse.reshape(-1, 3), normals=n, uvs=uv)
        parts.append(ObjPart(name or "default", mesh, _resolve_material(
            path, name, materials, usemtl_line, strict, library_missing)))
    return parts


def _resolve_material(path, name, materials, usemtl_line, strict, library_missing) -> ObjMaterial:
    if name is None:
        return ObjMaterial()
    if name in materials:
        return materials[name]
    line = usemtl_line[name]
    if strict and not library_missing:
        raise ObjError(path, line, f"usemtl names unknown material {name!r}")
    warnings.warn(f"{path}:{line}: unknown material {name!r}; using a default material",
                  ObjWarning, stacklevel=3)
    return ObjMaterial(name=name)
