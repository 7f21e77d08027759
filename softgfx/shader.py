"""Shader programs: a per-vertex and a per-fragment function, and the batch kernels softgfx writes
around them.

    def vertex(position, normal, uv, u):            # attributes by name, u = the uniforms
        clip = mat4_mul(u.mvp, 0, position[0], position[1], position[2], F1)
        return clip, normal, uv                      # the clip position, then the varyings in order

    def fragment(normal, uv, u, albedo):             # varyings, uniforms, textures by name
        c = texture(albedo, uv[0], uv[1])
        return (c[0] * u.tint[0], c[1], c[2], F1)    # one RGBA per output (a tuple of them if several)

    PROGRAM = shader_program("tinted", vertex, fragment, uniforms=[("mvp", 16), ("tint", 3)],
                             varyings=[("normal", 3), ("uv", 2)], textures=("albedo",))

The functions are plain module-level Python (numba compiles them, inlined into the loops). Their
parameters are bound by name:
- vertex: the attribute names (`attributes`, the MeshData layout by default) and `u`;
- fragment: the varying names, `u`, the texture names and `frag_coord` (x, y, window z, 1 / w);
- a uniform, attribute or varying of one float is a float32 scalar, of 2 to 16 floats a tuple
  (matrices row-major: `mat4_mul(u.mvp, 0, x, y, z, w)`); a uniform of more is a 1-D float32
  array;
- a texture is a sampler: `softgfx.texture.texture(sampler, s, t)` reads it with the level of
  detail of the `uv` varying's derivatives (sampler[0], sampler[1] are its texels and info).
The vertex function returns the clip position (x, y, z, w) followed by the varyings in declared
order (the clip position alone when there are none). The fragment function returns one RGBA tuple
(`outputs=1`) or a tuple of `outputs` of them; with `discards=True` it returns (keep, that).

`shader_program` writes the batch kernels of softgfx.pipeline's interface (a `prange` loop that
reads each fragment's inputs, calls the function, and stores what it returns) into a module of
softgfx.generated, named after a hash of its text, which includes a hash of the shader module's
source: an edited shader gets a new module and a new compile; an unchanged one loads from numba's
disk cache. (Helpers a shader calls from other files of softgfx and game are covered by the
numba cache directory's source hash, softgfx/__init__.py; helpers from a user's other files are
not, as everywhere in numba: edit one beside unchanged shaders and clear numba's cache.)

`stages=CachedStages(prepare, resolve, width)` splits a fragment function for the shade cache
(softgfx.shade_cache): `prepare` takes the fragment's parameters and returns a tuple of `width`
floats, `resolve(p, ...)` takes them, as float32, as `p` (plus `u` and the textures named in
`resolve_textures`, whose samplers carry zero derivatives: level 0) and returns the outputs; the
fragment kernel is resolve(prepare(...)).
"""
from __future__ import annotations

import hashlib
import importlib
import inspect
import keyword
import os
import re
import secrets
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import generated
from .pipeline import Program
from .shade_cache import FragmentStages
from .work_order import ROWS_PER_CALL

MESH_ATTRIBUTES = (("position", 3), ("normal", 3), ("uv", 2), ("tangent", 4))
"""The attribute layout of meshes made from softgfx.mesh.MeshData (softgfx.pipeline.ATTR_*)."""

_RESERVED = ("u", "frag_coord", "p")
TUPLE_MAX = 16   # a uniform of more floats reaches a shader as an array, not a tuple
_UV_DEFAULT = "uv"


@dataclass(frozen=True)
class CachedStages:
    """A fragment function split for the shade cache: see the module docstring."""

    prepare: object
    resolve: object
    width: int
    resolve_textures: tuple = ()
    footprint: object = None   # a kernel, as softgfx.shade_cache.FragmentStages.footprint


def shader_program(name: str, vertex, fragment=None, *, uniforms=(), attributes=MESH_ATTRIBUTES, varyings=(),
                   textures=(), outputs: int = 1, uv: str | None = _UV_DEFAULT, discards: bool = False,
                   stages: CachedStages | None = None) -> Program:
    """A softgfx.pipeline.Program whose kernels softgfx writes around `vertex` and `fragment`
    (None, without stages: depth only). `uv` names the varying whose derivatives pick the textures' level of
    detail (by default "uv", if there is one; None: no derivatives, every texture read at level 0)."""
    if not isinstance(name, str) or not name:
        raise TypeError(f"a program's name is a non-empty string, not {name!r}")
    attributes = _layout("attribute", name, attributes)
    varyings = _layout("varying", name, varyings)
    uniforms = _layout("uniform", name, uniforms)
    textures = _names("texture", name, textures)
    for t in textures:
        if t in varyings:
            raise ValueError(f"program {name}: texture {t!r} has the name of a varying")
    uv_slot = -1
    if uv is not None and (uv in varyings or uv is not _UV_DEFAULT):
        if uv not in varyings:
            raise ValueError(f"program {name}: no varying {uv!r} for the uv derivatives; it has {list(varyings)}")
        uv_slot, size = _offset(varyings, uv), varyings[uv]
        if size != 2:
            raise ValueError(f"program {name}: the uv varying {uv!r} must have 2 floats, not {size}")
    if isinstance(outputs, bool) or not isinstance(outputs, int) or outputs < 1:
        raise ValueError(f"program {name}: outputs must be an integer >= 1, not {outputs!r}")
    if fragment is not None and stages is not None:
        raise ValueError(f"program {name}: give a fragment function or its stages, not both")
    functions = {"vertex": vertex}
    if stages is not None:
        if isinstance(stages.width, bool) or not isinstance(stages.width, int) or stages.width < 1:
            raise ValueError(f"program {name}: stages need an integer width >= 1, not {stages.width!r}")
        if not set(_names("resolve texture", name, stages.resolve_textures)) <= set(textures):
            raise ValueError(f"program {name}: resolve_textures {stages.resolve_textures!r} must be among "
                             f"the textures {textures}")
        functions.update(prepare=stages.prepare, resolve=stages.resolve)
    elif fragment is not None:
        functions["fragment"] = fragment
    for role, fn in functions.items():
        _check_function(name, role, fn)

    gen = _Generator(name, uniforms, attributes, varyings, textures, int(outputs), discards)
    lines = gen.header(functions)
    lines += gen.vertex_kernel(vertex)
    if stages is not None:
        lines += gen.staged_kernels(stages, int(stages.width))
    elif fragment is not None:
        lines += gen.fragment_kernel(fragment)
    lines += gen.footer(functions)
    module = _load(name, "\n".join(lines) + "\n")

    fragment_stages = None
    if stages is not None:
        fragment_stages = FragmentStages(module.prepare, module.resolve, int(stages.width),
                                         resolve_textures=tuple(stages.resolve_textures),
                                         footprint=stages.footprint)
    shades = fragment is not None or stages is not None
    return Program(name, module.vertex, module.fragment if shades else None,
                   varyings=sum(varyings.values()), uniforms=list(uniforms.items()), textures=textures,
                   outputs=outputs, uv_slot=uv_slot, discards=discards, attributes=sum(attributes.values()),
                   stages=fragment_stages)


# ----------------------------------------------------------------------------- checks

def _good_name(key) -> bool:
    return (isinstance(key, str) and key.isidentifier() and not keyword.iskeyword(key)
            and not key.startswith("_") and key not in _RESERVED)


def _layout(kind: str, program: str, items) -> dict[str, int]:
    if isinstance(items, (str, dict)):
        raise TypeError(f"program {program}: the {kind}s are a list of (name, size) pairs, not {items!r}")
    out: dict[str, int] = {}
    for item in items:
        try:
            key, size = item
        except (TypeError, ValueError):
            raise ValueError(f"program {program}: each {kind} is (name, size), not {item!r}") from None
        if (not _good_name(key) or key in out or isinstance(size, bool) or not isinstance(size, (int, np.integer))
                or size < 1):
            raise ValueError(f"program {program}: bad {kind} {item!r} (a name that is an identifier, no "
                             f"keyword, not starting with _, none of {_RESERVED}, given once; an integer "
                             f"size >= 1)")
        out[key] = int(size)
    return out


def _names(kind: str, program: str, items) -> tuple:
    if isinstance(items, str):
        raise TypeError(f"program {program}: the {kind} names are a tuple of strings, not the string {items!r}")
    items = tuple(items)
    for t in items:
        if not _good_name(t) or items.count(t) > 1:
            raise ValueError(f"program {program}: bad {kind} name {t!r} (an identifier, no keyword, not "
                             f"starting with _, none of {_RESERVED}, given once)")
    return items


def _offset(layout: dict[str, int], key: str) -> int:
    offset = 0
    for k, size in layout.items():
        if k == key:
            return offset
        offset += size
    raise KeyError(key)


def _check_function(program: str, role: str, fn) -> None:
    """A shader function must be a module-level Python function, so that the generated module
    can import it by name (the compile helper does so in another process)."""
    target = getattr(fn, "py_func", fn)
    module = sys.modules.get(getattr(target, "__module__", None))
    if (not inspect.isfunction(target) or target.__qualname__ != target.__name__ or module is None
            or getattr(module, target.__name__, None) is not fn):
        raise TypeError(f"program {program}: the {role} shader must be a module-level function (a def at "
                        f"the top of an imported module), not {fn!r}")
    params = inspect.signature(target).parameters.values()
    if any(p.kind not in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params):
        raise TypeError(f"program {program}: the {role} shader takes plain named parameters only")


def _parameters(program: str, role: str, fn, available: dict[str, str]) -> list[str]:
    """The expressions the generated loop passes for fn's parameters, by name."""
    out = []
    for pname in inspect.signature(getattr(fn, "py_func", fn)).parameters:
        if pname not in available:
            raise ValueError(f"program {program}: the {role} shader's parameter {pname!r} is none of "
                             f"{sorted(available)}")
        out.append(available[pname])
    return out


# ----------------------------------------------------------------------------- the generated source

def _values(array: str, row: str, offset: int, size: int) -> str:
    """The expression reading `size` floats at `offset` of a row, as the shader sees them."""
    at = (lambda k: f"{array}[{row}, {k}]") if row else (lambda k: f"{array}[{k}]")
    if size == 1:
        return at(offset)
    if size > TUPLE_MAX:
        return f"{array}[{row}, {offset}:{offset + size}]" if row else f"{array}[{offset}:{offset + size}]"
    return "(" + ", ".join(at(offset + k) for k in range(size)) + ")"


def _flat_values(array: str, stride: int, offset: int, size: int) -> str:
    """`_values` of row i of a C-contiguous (rows, stride) array read through its flat view."""
    at = lambda k: f"{array}[{stride} * i + {k}]"
    if size == 1:
        return at(offset)
    if size > TUPLE_MAX:
        return f"{array}[{stride} * i + {offset}:{stride} * i + {offset + size}]"
    return "(" + ", ".join(at(offset + k) for k in range(size)) + ")"


# What a fragment row loop reads once, before its loop: flat views of the run's interpolated inputs
# and of its rows of the outputs, indexed from the run's first fragment with strides the generated
# source spells out as numbers. (Through 2-D indices, or offset by the run's start, the addresses
# are not ones LLVM can analyse, and it keeps the loop scalar.)
_FLAT_INPUTS = ["frag_coord_ = frag_coord.reshape(frag_coord.size)",
                "vary_ = vary.reshape(vary.size)",
                "deriv_ = deriv.reshape(deriv.size)"]


def _flat_targets(target: str, count: int) -> list[str]:
    """Flat views `{target}_{o}` of rows lo .. hi of the bound ones of `count` (rows, 4) targets
    (an unbound one names another flat float32 array, so that the name has one type; no store
    reaches it)."""
    lines = []
    for o in range(count):
        lines += [f"if len({target}) > {o}:",
                  f"    {target}_{o} = {target}[{o}].reshape({target}[{o}].size)[4 * lo:4 * hi]",
                  "else:", f"    {target}_{o} = frag_coord_"]
    return lines


class _Generator:
    def __init__(self, name, uniforms, attributes, varyings, textures, outputs, discards):
        self.name, self.uniforms, self.attributes, self.varyings = name, uniforms, attributes, varyings
        self.textures, self.outputs, self.discards = textures, outputs, discards

    def _fields(self, layout, array, row) -> dict[str, str]:
        out, offset = {}, 0
        for key, size in layout.items():
            out[key] = _values(array, row, offset, size)
            offset += size
        return out

    def _uniforms(self) -> str:
        if not self.uniforms:
            return "Uniforms()"
        return "Uniforms(" + ", ".join(self._fields(self.uniforms, "u", "").values()) + ")"

    def _samplers(self, derivs: bool, names=None) -> dict[str, str]:
        """The sampler of each texture (softgfx.texture.texture): its header decoded once for the
        run (`par_k`: `_setup`), and its mip levels for the run's uv derivatives (`levels[k]`,
        `blends[k]`: `_fragment_kernel`) or, without derivatives, level 0."""
        lod = (lambda k: f"levels[{k}, i], blends[{k}, i]") if derivs else (lambda k: "np.int32(0), F0")
        return {t: f"(texels[{k}], infos[{k}], par_{k}, {lod(k)})" for k, t in enumerate(self.textures)
                if names is None or t in names}

    def header(self, functions) -> list[str]:
        return [f"# Generated by softgfx.shader for the program {self.name!r} "
                f"(shaders: {', '.join(_qualified(f) for f in functions.values())}).",
                f"# Source hashes: {', '.join(_source_digest(f) for f in functions.values())}.",
                "# Do not edit: softgfx writes a new module when the shaders change.",
                "import importlib",
                "from collections import namedtuple",
                "",
                "import numpy as np",
                "from numba import prange",
                "",
                "from softgfx.interpolate import PLANE_CHUNK, SERIAL_BELOW, interpolated, plane_arrays, "
                "triangle_planes",
                "from softgfx.jit import inlined, kernel, refcount_free",
                "from softgfx.texture import mip_lods, sampler_params",
                "",
                "F0 = np.float32(0.0)",
                f"ROWS_PER_CALL = {ROWS_PER_CALL}",
                f"Uniforms = namedtuple('Uniforms', {list(self.uniforms)!r})",
                ""]

    def _setup(self, *argument_lists) -> list[str]:
        """What the row function reads once, before its loop: the uniforms, if a shader takes them,
        and the samplers' decoded headers and mip levels (see `_samplers`)."""
        lines = [f"U = {self._uniforms()}"] if any("U" in a for a in argument_lists) else []
        text = " ".join(e for a in argument_lists for e in a)
        for k in range(len(self.textures)):
            if re.search(rf"\bpar_{k}\b", text):
                lines.append(f"par_{k} = sampler_params(infos[{k}])")
        return lines

    def _fragment_setup(self, target: str, *argument_lists) -> list[str]:
        """`_setup` of a fragment row loop, after the flat views of its inputs and `target`s."""
        return _FLAT_INPUTS + _flat_targets(target, self.outputs) + self._setup(*argument_lists)

    def vertex_kernel(self, fn) -> list[str]:
        available = self._fields(self.attributes, "attrs", "i")
        available["u"] = "U"
        args = _parameters(self.name, "vertex", fn, available)
        body = [f"r = _vertex({', '.join(args)})"]
        clip = "r" if not self.varyings else "r[0]"
        body += [f"clip[i, {c}] = {clip}[{c}]" for c in range(4)]
        offset = 0
        for k, size in enumerate(self.varyings.values()):
            if size == 1:
                body.append(f"vary[i, {offset}] = r[{k + 1}]")
            else:
                body += [f"vary[i, {offset + c}] = r[{k + 1}][{c}]" for c in range(size)]
            offset += size
        return _kernel("vertex", "attrs, u, clip, vary", "attrs", self._setup(args), body)

    def _fragment_inputs(self, role, fn) -> list[str]:
        available, offset, stride = {}, 0, sum(self.varyings.values())
        for key, size in self.varyings.items():
            available[key] = _flat_values("vary_", stride, offset, size)
            offset += size
        available.update(self._samplers(True))
        available["u"] = "U"
        available["frag_coord"] = _flat_values("frag_coord_", 4, 0, 4)
        return _parameters(self.name, role, fn, available)

    def _store(self, result: str, target: str, element) -> list[str]:
        """Stores of the outputs `result`, channel c of output o into `element(o, c)`, for the
        targets bound (a framebuffer may bind fewer than the program's outputs, or none)."""
        lines = []
        for o in range(self.outputs):
            value = result if self.outputs == 1 else f"{result}[{o}]"
            lines.append(f"if len({target}) > {o}:")
            lines += [f"    {element(o, c)} = {value}[{c}]" for c in range(4)]
        return lines

    @staticmethod
    def _run_row(o: int, c: int) -> str:
        """Channel c of output o of fragment lo + i, in the flat views of `_flat_targets`."""
        return f"outs_{o}[4 * i + {c}]"

    def fragment_kernel(self, fn) -> list[str]:
        args = self._fragment_inputs("fragment", fn)
        body = [f"r = _fragment({', '.join(args)})"]
        if self.discards:
            body += ["if not r[0]:", "    keep_[i] = 0", "r = r[1]"]
        setup = ["keep_ = keep[lo:hi]"] + self._fragment_setup("outs", args)
        return _fragment_kernel("fragment", "outs, keep", setup, body + self._store("r", "outs", self._run_row))

    def staged_kernels(self, stages: CachedStages, width: int) -> list[str]:
        if self.discards:
            raise ValueError(f"program {self.name}: cached stages cannot discard")
        args = self._fragment_inputs("prepare", stages.prepare)
        available = self._samplers(False, set(stages.resolve_textures))
        available["u"] = "U"
        available["p"] = "p"
        rargs = _parameters(self.name, "resolve", stages.resolve, available)
        prepare = f"p = _prepare({', '.join(args)})"
        # resolve sees float32s whether the values come from prepare or from the cache
        as_kept = "p = (" + ", ".join(f"np.float32(p[{c}])" for c in range(width)) + ("," if width == 1 else "") + ")"
        resolve = f"r = _resolve({', '.join(rargs)})"
        kept = "(" + ", ".join(f"values[y, x, {c}]" for c in range(width)) + ("," if width == 1 else "") + ")"
        return (_fragment_kernel("fragment", "outs, keep", self._fragment_setup("outs", args, rargs),
                                 [prepare, as_kept, resolve] + self._store("r", "outs", self._run_row))
                + _fragment_kernel("prepare", "values",
                                   _FLAT_INPUTS + [f"values_ = values.reshape(values.size)[{width} * lo:{width} * hi]"]
                                   + self._setup(args),
                                   [prepare] + [f"values_[{width} * i + {c}] = p[{c}]" for c in range(width)])
                + _kernel("resolve", "fx, fy, values, u, texels, infos, targets", "fx", self._setup(rargs),
                          ["x, y = np.uint64(fx[i]), np.uint64(fy[i])", f"p = {kept}", resolve]
                          + self._store("r", "targets", lambda o, c: f"targets[{o}][y, x, {c}]")))

    def footer(self, functions) -> list[str]:
        # After the kernels: importing the shaders' module may import this one again (the compile
        # helper imports this module first), and then finds the kernels already defined.
        lines = [""]
        for role, fn in functions.items():
            target = getattr(fn, "py_func", fn)
            lines.append(f"_{role} = importlib.import_module({target.__module__!r}).{target.__name__}")
            lines.append(f"if not hasattr(_{role}, 'py_func'):")
            lines.append(f"    _{role} = inlined(_{role})")
        return lines


def _kernel(name: str, args: str, rows: str, setup: list[str], body: list[str]) -> list[str]:
    """The kernel `name(args)`, which runs `body` for each row i of `rows` after `setup`.

    The kernel's parallel loop hands out runs of ROWS_PER_CALL rows to `_name_rows(lo, hi, args)`,
    a plain loop into which numba inlines the shader functions, compiled without reference
    counting (softgfx.jit.refcount_free: a shader allocates no array). (Inlined into the parallel
    loop itself, they trip numba's parfor analysis; called once a row, LLVM does not inline them
    and each costs a call.) Each row is computed alone, so the split changes no bit."""
    return (["", "", "@kernel(parallel=True)", f"def {name}({args}):", f"    n = {rows}.shape[0]",
             "    for k in prange((n + ROWS_PER_CALL - 1) // ROWS_PER_CALL):",
             f"        _{name}_rows(k * ROWS_PER_CALL, min(n, (k + 1) * ROWS_PER_CALL), {args})",
             "", "", "@refcount_free", f"def _{name}_rows(lo, hi, {args}):"]
            + ["    " + line for line in setup] + ["    for i in range(lo, hi):"] + ["        " + line for line in body])


def _fragment_kernel(name: str, outputs: str, setup: list[str], body: list[str]) -> list[str]:
    """The fragment-side kernel `name(fragments, u, texels, infos, outputs)`: the triangle planes
    of the draw (softgfx.interpolate), then `body` for each fragment i of a run [lo, hi), after
    `setup`, with the run's frag_coord, vary and deriv interpolated just before by the parallel
    loop (which may allocate; see `_kernel` for the runs), and, if the body samples textures with
    derivatives, the run's mip levels of every texture (softgfx.texture.mip_lods). Fewer than
    SERIAL_BELOW fragments run on the calling thread."""
    lods = any("levels[" in line for line in body)
    rows = f"frag_coord, vary, deriv, {'levels, blends, ' if lods else ''}u, texels, infos, {outputs}"
    pick = ["levels, blends = mip_lods(deriv, infos)"] if lods else []
    planes = "tx, ty, tz, tiw, tarea, twt, tsrc, indices, varyings"
    return (["", "", "@kernel(parallel=True)", f"def {name}(fragments, u, texels, infos, {outputs}):",
             f"    fx, fy, ftri, first, count, {planes}, uv_slot = fragments",
             "    n = fx.shape[0]",
             "    need, planes, tri_vary = plane_arrays(ftri, first, count, varyings.shape[1])",
             "    if n < SERIAL_BELOW:",
             f"        triangle_planes(first, {planes}, planes, tri_vary, need)",
             "        frag_coord, vary, deriv = interpolated(fx, fy, ftri, first, planes, tri_vary, uv_slot)"]
            + ["        " + line for line in pick]
            + [f"        _{name}_rows(np.int64(0), n, {rows})",   # (a literal 0 would compile the rows once more)
               "        return",
               "    for k in prange((count + PLANE_CHUNK - 1) // PLANE_CHUNK):",
               "        lo = k * PLANE_CHUNK",
               "        hi = min(count, lo + PLANE_CHUNK)",
               f"        triangle_planes(first + lo, {planes}, planes[lo:hi], tri_vary[lo:hi], need[lo:hi])",
               "    for k in prange((n + ROWS_PER_CALL - 1) // ROWS_PER_CALL):",
               "        lo = k * ROWS_PER_CALL",
               "        hi = min(n, lo + ROWS_PER_CALL)",
               "        frag_coord, vary, deriv = interpolated(fx[lo:hi], fy[lo:hi], ftri[lo:hi], first, planes, "
               "tri_vary, uv_slot)"]
            + ["        " + line for line in pick]
            + [f"        _{name}_rows(lo, hi, {rows})",
               "", "", "@refcount_free", f"def _{name}_rows(lo, hi, {rows}):"]
            + ["    " + line for line in setup]
            + ["    for i in range(hi - lo):"]
            + ["        " + line for line in body])


def _qualified(fn) -> str:
    target = getattr(fn, "py_func", fn)
    return f"{target.__module__}.{target.__name__}"


def _source_digest(fn) -> str:
    """A hash of the whole source file defining fn (its helpers in the same file included)."""
    target = getattr(fn, "py_func", fn)
    try:
        data = Path(inspect.getsourcefile(target)).read_bytes()
    except (OSError, TypeError):
        data = inspect.getsource(target).encode()
    return hashlib.sha256(data.replace(b"\r\n", b"\n")).hexdigest()[:12]   # the same for a CRLF checkout


def _load(name: str, source: str):
    """Write `source` as a module of softgfx.generated (once: the file name is its hash) and import it."""
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    stem = re.sub(r"\W+", "_", name.lower()).strip("_") or "program"
    module_name = f"{generated.__name__}.{stem}_{digest}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    path = generated.DIRECTORY / f"{stem}_{digest}.py"
    if not path.exists():
        # Written whole under another name, then linked into place only if still absent, so that
        # a file another process wrote (and numba stamped) is never replaced.
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
        try:
            tmp.write_text(source, encoding="utf-8")
            try:
                os.link(tmp, path)
            except FileExistsError:
                pass
            except OSError:   # a file system without hard links
                os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    importlib.invalidate_caches()   # (the import system may have listed the directory before the file)
    return importlib.import_module(module_name)
