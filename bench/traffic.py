"""The model of render-target bytes touched in a frame (an estimate, not a measurement).

Targets: colour and bright are float32 RGBA (16 B per pixel), depth and the shadow map float32
(4 B), the visibility buffer int32 (4 B), FXAA's luma plane float32 (4 B), the output uint8 RGB
(3 B). W x H is the screen, S x S the shadow map, B the bloom image (W x H, or halved per
bloom level). Every target byte a kernel sweep reads or writes counts once per sweep; reads of
neighbours (blur taps, the FXAA edge search, texture filtering) are assumed to hit the cache and
are not counted again. Textures (albedo, normal maps, ...) are not render targets and are not
counted, except the shadow map, which the main pass samples.

    shadow     clear S^2 x 4 (write); each fragment that passes the depth test: 4 read + 4 write
    main       clear colour + bright 2 x W H x 16 and depth W H x 4 (writes);
               depth test as above; each deferred (visibility-buffer) batch that shades: fill the
               buffer W H x 4, 4 B per passed fragment, two reads of it while gathering 2 x W H x 4;
               each fragment shaded in a deferred batch writes its outputs (16 B per colour target
               it writes); each fragment shaded by a forward draw (all of them blended in this
               game) reads and writes them (32 B per target); 3x3 PCF: 9 x 4 B of shadow map
               per fragment of the surface program (ship, ground) when shadows are on
    hologram   clear depth W H x 4; depth test and forward (blended) shading as above
    bloom      each 2x2 box halving reads its input and writes its output (16 B per pixel);
               each of the 2 x iterations blur passes reads and writes B x 16 B (an upper bound:
               the passes compute only inside each row's span of glowing pixels)
    composite  FXAA's luma pre-pass reads colour (16) and writes luma (4) per pixel; the fused
               FXAA + composite + 8-bit conversion reads colour (16), luma (4), bloom (B x 16; a
               reduced bloom is first widened to W columns: B rows x W x 16 written and read),
               the vignette (16, only while the red flash is on) and writes the output (3);
               with FXAA's history (quality, cache_static) the pre-pass also reads the last
               luma (4) and the fused pass each pixel's kept plan (5)

Fragments that fail the depth test are not counted (the pipeline does not count them), so the
depth-test term is a lower bound; the rest is an upper bound on DRAM traffic (caches absorb some).
Pixels served from the shade cache are not counted as shaded (their copies are not modelled).
"""
from __future__ import annotations

COLOR_BYTES = 16
DEPTH_BYTES = 4
VIS_BYTES = 4
LUMA_BYTES = 4
PLAN_BYTES = 5      # FXAA's kept plan per pixel: a uint8 code and a float32 weight
OUT_BYTES = 3
PCF_TAPS = 9
COLOR_TARGETS = 2          # the main framebuffer: colour + bright (MRT)
SHADOWED_PROGRAMS = ("surface",)


def _half(n: int) -> int:
    return max(1, (n + 1) // 2)


def bloom_size(width: int, height: int, levels: int) -> tuple[int, int]:
    """(w, h) of the bloom image after `levels` halvings (softgfx.post.half_size rounds up)."""
    w, h = width, height
    for _ in range(levels):
        w, h = _half(w), _half(h)
    return w, h


def frame_bytes(width: int, height: int, options: dict, frame: dict, program_outputs: dict) -> dict:
    """Bytes touched per pass: {'passes': {pass: bytes}, 'terms': [[pass, term, bytes], ...], 'total'}.

    `options`: the GameRenderer options (defaults filled in); `frame`: a PassProfiler frame plus
    'flash' (the world's red-flash alpha); `program_outputs`: {program name: colour outputs}.
    """
    wh = width * height
    terms: list[list] = []

    def add(pass_name, term, nbytes):
        terms.append([pass_name, term, int(nbytes)])

    pc = frame.get("pass_counters", {})
    shaded = frame.get("shaded", {})
    batches = frame.get("batches", {})

    def geometry(pass_name):
        passed = pc.get(pass_name, {}).get("fragments_passed", 0)
        if passed:
            add(pass_name, "depth test (passed fragments, read + write)", passed * 2 * DEPTH_BYTES)
        n_batches = batches.get(pass_name, 0)
        if n_batches:
            add(pass_name, "visibility buffer (fill, write per fragment, 2 gather reads)",
                n_batches * 3 * wh * VIS_BYTES + passed * VIS_BYTES)
        for key, n in shaded.get(pass_name, {}).items():
            program, _, path = key.partition("/")
            targets = min(program_outputs.get(program, COLOR_TARGETS), COLOR_TARGETS)
            per = targets * COLOR_BYTES * (1 if path == "deferred" else 2)
            add(pass_name, f"merge {program} ({path})", n * per)
            if program in SHADOWED_PROGRAMS and options.get("shadows", True):
                add(pass_name, f"3x3 PCF shadow-map reads ({program})", n * PCF_TAPS * DEPTH_BYTES)

    s = int(options.get("shadow_size", 1024))
    add("shadow", "clear shadow map", s * s * DEPTH_BYTES)
    geometry("shadow")
    add("main", "clear colour + bright", COLOR_TARGETS * wh * COLOR_BYTES)
    add("main", "clear depth", wh * DEPTH_BYTES)
    geometry("main")
    if options.get("hologram", True):
        add("hologram", "clear depth", wh * DEPTH_BYTES)
        geometry("hologram")
    levels = int(options.get("bloom_levels", 0))
    bw, bh = bloom_size(width, height, levels)
    if options.get("bloom", True):
        w, h = width, height
        for _ in range(levels):
            nw, nh = _half(w), _half(h)
            add("bloom", "2x2 box downsample", (w * h + nw * nh) * COLOR_BYTES)
            w, h = nw, nh
        passes = 2 * int(options.get("bloom_iterations", 3))
        add("bloom", f"{passes} blur passes", passes * 2 * bw * bh * COLOR_BYTES)
    fxaa = options.get("fxaa", "quality")
    if fxaa == "quality" and options.get("cache_static", True):
        # FXAA's history: the luma pass also reads the last frame's luma; the fused pass reads each
        # pixel's kept plan (a code byte and a float32 weight) and, where blocks are decided again,
        # the luma (counted in full: an upper bound).
        add("composite", "FXAA luma pre-pass, compared with the last frame's", wh * (COLOR_BYTES + 2 * LUMA_BYTES))
        add("composite", "colour + luma + plan reads", wh * (COLOR_BYTES + LUMA_BYTES + PLAN_BYTES))
    elif fxaa != "off":
        add("composite", "FXAA luma pre-pass", wh * (COLOR_BYTES + LUMA_BYTES))
        add("composite", "colour + luma reads", wh * (COLOR_BYTES + LUMA_BYTES))
    else:
        add("composite", "colour reads", wh * COLOR_BYTES)
    if options.get("bloom", True):
        add("composite", "bloom reads", bw * bh * COLOR_BYTES)
        if (bw, bh) != (width, height):
            add("composite", "bloom widened to W columns (write + read)", 2 * bh * width * COLOR_BYTES)
    if frame.get("flash", 0.0):
        add("composite", "vignette reads (red flash on)", wh * COLOR_BYTES)
    add("composite", "8-bit RGB output", wh * OUT_BYTES)

    per_pass: dict[str, int] = {}
    for p, _, n in terms:
        per_pass[p] = per_pass.get(p, 0) + n
    return {"passes": per_pass, "terms": terms, "total": sum(per_pass.values())}
