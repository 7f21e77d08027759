"""Text overlays over the game picture: the F3 stats, the pause screen, the game-over screen.

What to say lives here, as plain data (`TextBlock`); how to draw it lives with each display
(pyglet labels, Tk canvas text) and, for frames written to files, in `draw_blocks` (Pillow).
Text sizes are fractions of the picture height, so an overlay looks the same at any size.
"""

from __future__ import annotations

from dataclasses import dataclass

# Where a block sits: its top-left corner near the picture's top-left, or centred.
ANCHOR_TOP_LEFT = "top-left"
ANCHOR_CENTER = "center"

SMALL_TEXT = 0.034       # line height as a fraction of the picture height (stats)
LARGE_TEXT = 0.075       # (pause, game over: first line; the lines below are SMALL_TEXT * 1.4)
MIN_TEXT_PX = 9          # never smaller than this many pixels
MARGIN = 0.02            # gap between a top-left block and the picture's edges (x height)

TEXT_COLOUR = (255, 255, 255)
TITLE_COLOUR = (255, 215, 120)
SHADOW_COLOUR = (0, 0, 0)


@dataclass(frozen=True)
class TextBlock:
    """Lines of text drawn together. key names the slot ("stats" or "screen") so a display
    can reuse its text objects; the first line of a centred block is its (larger) title."""

    key: str
    lines: tuple[str, ...]
    anchor: str = ANCHOR_TOP_LEFT

    def line_heights(self, picture_height: int) -> list[int]:
        """Pixel height of each line for a picture `picture_height` pixels tall."""
        small = max(MIN_TEXT_PX, round(SMALL_TEXT * picture_height))
        if self.anchor != ANCHOR_CENTER:
            return [small] * len(self.lines)
        large = max(MIN_TEXT_PX, round(LARGE_TEXT * picture_height))
        body = max(MIN_TEXT_PX, round(SMALL_TEXT * 1.4 * picture_height))
        return [large] + [body] * (len(self.lines) - 1)

    def line_colour(self, index: int) -> tuple[int, int, int]:
        return TITLE_COLOUR if self.anchor == ANCHOR_CENTER and index == 0 else TEXT_COLOUR


def stats_block(*, fps: float, tick_rate: float, render_ms: float, present_ms: float,
                sections: dict, internal_size, window_size, display_name: str,
                dropped_ticks: int, tick: int, seed: int | None = None,
                render_threads: int | None = None) -> TextBlock:
    """The F3 overlay: frame rate, frame time and its passes (the renderer's profiler)."""
    lines = [
        f"{fps:5.1f} fps   sim {tick_rate:4.1f} ticks/s   tick {tick}"
        + ("" if seed is None else f"   seed {seed}"),
        f"render {render_ms:6.1f} ms   present {present_ms:5.1f} ms ({display_name})",
        f"internal {internal_size[0]}x{internal_size[1]}   window "
        f"{window_size[0]}x{window_size[1]}   dropped ticks {dropped_ticks}"
        + ("" if render_threads is None else f"   render threads {render_threads}"),
    ]
    for name, ms in sections.items():
        lines.append(f"  {name:<14} {ms:6.2f} ms")
    return TextBlock("stats", tuple(lines), ANCHOR_TOP_LEFT)


def pause_block() -> TextBlock:
    return TextBlock("screen", ("PAUSED", "P to resume   Esc to quit"), ANCHOR_CENTER)


def game_over_block(score: int, best_score: int, *, new_best: bool, can_restart: bool = True
                    ) -> TextBlock:
    """The game-over screen: this round's score and the best score."""
    lines = ["GAME OVER", f"Score {score}",
             f"Best {best_score}" + ("   - a new best!" if new_best else "")]
    if can_restart:
        lines.append("R to play again   Esc to quit")
    return TextBlock("screen", tuple(lines), ANCHOR_CENTER)


def replay_end_block(ticks: int) -> TextBlock:
    return TextBlock("screen", ("END OF REPLAY", f"{ticks} ticks played", "Esc to quit"),
                     ANCHOR_CENTER)


def loading_block(compiled: int | None = None, seconds: float = 0.0) -> TextBlock:
    """The loading screen; with `compiled` (kernels compiled so far), the first run's compile."""
    if compiled is None:
        return TextBlock("screen", ("SpaceFlight", "loading the renderer..."), ANCHOR_CENTER)
    return TextBlock("screen", ("SpaceFlight", "compiling the render kernels (first run only)",
                                f"{compiled} compiled, {seconds:.0f} s - Esc quits"), ANCHOR_CENTER)


def block_layout(block: TextBlock, width: int, height: int, text_widths=None):
    """Where each line goes: a list of (x, y, line_height) with (x, y) the top-left of the line
    in picture pixels (y down). Centred lines need their widths (`text_widths`, one per line);
    without them they are placed as if zero wide (their centre x)."""
    heights = block.line_heights(height)
    gap = [round(h * 0.25) for h in heights]
    if block.anchor == ANCHOR_CENTER:
        total = sum(heights) + sum(gap[:-1])
        y = (height - total) // 2
        widths = text_widths or [0] * len(heights)
        placed = []
        for h, g, w in zip(heights, gap, widths):
            placed.append(((width - w) // 2, y, h))
            y += h + g
        return placed
    margin = round(MARGIN * height)
    y = margin
    placed = []
    for h, g in zip(heights, gap):
        placed.append((margin, y, h))
        y += h + g
    return placed


_FONTS: dict[int, object] = {}


def _font(pixel_height: int):
    """Pillow's bundled font at about `pixel_height` pixels per line (cached)."""
    font = _FONTS.get(pixel_height)
    if font is None:
        from PIL import ImageFont
        try:
            font = ImageFont.load_default(size=max(1, round(pixel_height * 0.8)))
        except TypeError:                      # Pillow < 10.1: one fixed bitmap font
            font = ImageFont.load_default()
        _FONTS[pixel_height] = font
    return font


def draw_blocks(image, blocks) -> None:
    """Draw TextBlocks onto a Pillow RGB image in place (white text with a dark shadow)."""
    if not blocks:
        return
    from PIL import ImageDraw
    draw = ImageDraw.Draw(image)
    width, height = image.size
    for block in blocks:
        heights = block.line_heights(height)
        fonts = [_font(h) for h in heights]
        widths = [round(draw.textlength(line, font=f)) for line, f in zip(block.lines, fonts)]
        for i, ((x, y, h), line, font) in enumerate(
                zip(block_layout(block, width, height, widths), block.lines, fonts)):
            shadow = max(1, h // 12)
            draw.text((x + shadow, y + shadow), line, font=font, fill=SHADOW_COLOUR)
            draw.text((x, y), line, font=font, fill=block.line_colour(i))
