"""Replays: a recorded game is its seed, its flags and one input byte per tick.

Since the simulation is deterministic, those few bytes replay a whole game exactly; the
digest of the final state (`world_state_digest`) tells whether two runs ended identically.

File format (all integers little-endian)
---------------------------------------
  header   8s  magic b"SFREPLAY"
           u16 format version (FORMAT_VERSION)
           u16 simulation rules version (game.sim.SIM_RULES_VERSION at recording time)
           u16 flags (bit 0: endless mode; other bits must be 0)
           u64 world seed
  inputs   one byte per tick: TickInput.to_bits() (0..63)
  trailer  u32 tick count
           u32 CRC-32 (zlib) of every byte before it (header, inputs, tick count)

The count and checksum come last so a recording streams straight to disk; a file that was cut
short (a crash while recording) fails the size check and is reported as truncated.
"""

import hashlib
import os
import struct
import zlib
from dataclasses import dataclass

import numpy as np

from game.sim import SIM_RULES_VERSION, TickInput, World
from game.sim.tick_input import ALL_BITS

MAGIC = b"SFREPLAY"
FORMAT_VERSION = 1
FLAG_ENDLESS = 1
KNOWN_FLAGS = FLAG_ENDLESS
_HEADER = struct.Struct("<8sHHHQ")
_TRAILER = struct.Struct("<II")
HEADER_SIZE = _HEADER.size
TRAILER_SIZE = _TRAILER.size
MAX_TICKS = 2**32 - 1
_BYTES = tuple(bytes((b,)) for b in range(256))   # one-byte objects, shared (no per-tick allocation)


class ReplayError(ValueError):
    """A replay file that cannot be used: truncated, corrupted, edited or not a replay."""


@dataclass(frozen=True)
class Replay:
    """A loaded replay: build World(seed, endless) and feed it `inputs`, one byte per tick."""

    seed: int
    endless: bool
    inputs: bytes
    sim_version: int = SIM_RULES_VERSION

    @property
    def tick_count(self) -> int:
        return len(self.inputs)

    def tick_inputs(self):
        """The recorded TickInputs, in order."""
        return (TickInput.from_bits(b) for b in self.inputs)


class ReplayWriter:
    """Records one game to `path`: call record() once per tick, then close() (or use `with`)."""

    def __init__(self, path, seed: int, endless: bool = False):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
                or not 0 <= seed < 2**64:
            raise ValueError(f"replay seed must be an integer in [0, 2**64), got {seed!r}")
        self.path = os.fspath(path)
        self.seed = int(seed)
        self.endless = bool(endless)
        self.tick_count = 0
        header = _HEADER.pack(MAGIC, FORMAT_VERSION, SIM_RULES_VERSION,
                              FLAG_ENDLESS if self.endless else 0, self.seed)
        self._file = open(self.path, "wb")
        self._file.write(header)
        self._crc = zlib.crc32(header)

    def record(self, tick_input) -> None:
        """Append one tick's input (a TickInput or its bits)."""
        if self._file is None:
            raise ValueError(f"replay {self.path!r} is already closed")
        bits = tick_input.to_bits() if isinstance(tick_input, TickInput) else tick_input
        if isinstance(bits, bool) or not isinstance(bits, (int, np.integer)) \
                or not 0 <= bits <= ALL_BITS:
            raise ValueError(f"not a tick input: {tick_input!r}")
        if self.tick_count >= MAX_TICKS:
            raise ValueError(f"replay {self.path!r} is full ({MAX_TICKS} ticks)")
        byte = _BYTES[bits]
        self._file.write(byte)
        self._crc = zlib.crc32(byte, self._crc)
        self.tick_count += 1

    def close(self) -> None:
        """Write the tick count and checksum and close the file (calling it again does nothing)."""
        if self._file is None:
            return
        count = struct.pack("<I", self.tick_count)
        crc = zlib.crc32(count, self._crc)
        try:
            self._file.write(count + struct.pack("<I", crc))
        finally:
            self._file.close()
            self._file = None

    def __enter__(self) -> "ReplayWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def load_replay(path) -> Replay:
    """Read and verify a replay file; ReplayError (naming the file) if it cannot be used."""
    name = os.fspath(path)
    try:
        with open(name, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ReplayError(f"replay {name!r}: cannot read it: {e.strerror or e}") from e
    if not data:
        raise ReplayError(f"replay {name!r} is empty")
    if data[:len(MAGIC)] != MAGIC[:len(data)]:
        raise ReplayError(f"{name!r} is not a SpaceFlight replay (bad magic)")
    if len(data) < HEADER_SIZE + TRAILER_SIZE:
        raise ReplayError(f"replay {name!r} is truncated ({len(data)} bytes, shorter than the "
                          f"{HEADER_SIZE + TRAILER_SIZE}-byte header and trailer)")
    magic, version, sim_version, flags, seed = _HEADER.unpack_from(data, 0)
    if version != FORMAT_VERSION:
        raise ReplayError(f"replay {name!r} has format version {version}; this program reads "
                          f"version {FORMAT_VERSION}")
    count, crc = _TRAILER.unpack_from(data, len(data) - TRAILER_SIZE)
    expected_size = HEADER_SIZE + count + TRAILER_SIZE
    if len(data) != expected_size:
        raise ReplayError(f"replay {name!r} is truncated or damaged: {len(data)} bytes, but its "
                          f"trailer claims {count} ticks ({expected_size} bytes)")
    actual_crc = zlib.crc32(memoryview(data)[:len(data) - 4])
    if actual_crc != crc:
        raise ReplayError(f"replay {name!r} is corrupt or was edited: CRC-32 {actual_crc:08x} "
                          f"does not match the recorded {crc:08x}")
    if flags & ~KNOWN_FLAGS:
        raise ReplayError(f"replay {name!r} uses unknown flags 0x{flags:04x}")
    if sim_version != SIM_RULES_VERSION:
        raise ReplayError(f"replay {name!r} was recorded with simulation rules version "
                          f"{sim_version}; this program has version {SIM_RULES_VERSION} and "
                          f"would not play it back the same")
    inputs = bytes(data[HEADER_SIZE:HEADER_SIZE + count])
    if count and max(inputs) > ALL_BITS:
        raise ReplayError(f"replay {name!r} holds an unknown input byte "
                          f"0x{max(inputs):02x} (valid: 0..0x{ALL_BITS:02x})")
    return Replay(seed=seed, endless=bool(flags & FLAG_ENDLESS), inputs=inputs,
                  sim_version=sim_version)


def simulate_replay(replay: Replay, ticks: int | None = None) -> World:
    """A fresh World stepped through the replay's inputs (the first `ticks` of them if given)."""
    world = World(replay.seed, endless=replay.endless)
    inputs = replay.inputs if ticks is None else replay.inputs[:ticks]
    step = world.step
    from_bits = TickInput.from_bits
    for b in inputs:
        step(from_bits(b))
    return world


def world_state_digest(world: World) -> str:
    """SHA-256 (hex) over every state array and scalar of `world`, generator state included.

    Arrays contribute their name, dtype, shape and little-endian bytes; scalars their name and
    an exact text form (floats as float.hex), so equal digests mean bit-identical states.
    """
    h = hashlib.sha256()
    for name, array in world.state_arrays():
        le = array.astype(array.dtype.newbyteorder("<"), copy=False)
        h.update(f"{name}:{le.dtype.str}:{le.shape};".encode())
        h.update(np.ascontiguousarray(le).tobytes())
    for name, value in world.state_scalars():
        text = value.hex() if isinstance(value, float) else repr(value)
        h.update(f"{name}={text};".encode())
    return h.hexdigest()
