"""Tests of game.replay: record / load / re-simulate, the file format, damaged files, digests."""

import struct
import zlib

import pytest

from game.replay import (
    FORMAT_VERSION, ReplayError, ReplayWriter, load_replay, simulate_replay, world_state_digest,
)
from game.sim import SIM_RULES_VERSION, Autopilot, TickInput, World


def record_autopilot_flight(path, seed=77, ticks=600, endless=False):
    """Fly World(seed) with the autopilot for `ticks`, recording; returns (world, input bits)."""
    world = World(seed, endless=endless)
    pilot = Autopilot(seed + 1, lapse_rate=0.3)
    bits = []
    with ReplayWriter(path, seed, endless) as writer:
        for _ in range(ticks):
            inp = pilot.decide(world)
            writer.record(inp)
            bits.append(inp.to_bits())
            world.step(inp)
    return world, bits


def write_raw(path, magic=b"SFREPLAY", version=FORMAT_VERSION, sim=SIM_RULES_VERSION, flags=0,
              seed=5, inputs=b"\x00\x01\x10", count=None, fix_crc=True):
    """A replay file assembled by hand from the documented layout (an independent writer)."""
    body = struct.pack("<8sHHHQ", magic, version, sim, flags, seed) + inputs
    body += struct.pack("<I", len(inputs) if count is None else count)
    crc = zlib.crc32(body) if fix_crc else 0x12345678
    path.write_bytes(body + struct.pack("<I", crc))
    return path


def test_recorded_autopilot_flight_replays_to_the_identical_state(tmp_path):
    path = tmp_path / "flight.sfr"
    world, bits = record_autopilot_flight(path)
    assert world.score >= 1                               # a flight worth checking
    replay = load_replay(path)
    assert replay.seed == 77 and replay.endless is False and replay.tick_count == 600
    assert list(replay.inputs) == bits
    again = simulate_replay(replay)
    assert again.tick == 600
    assert world_state_digest(again) == world_state_digest(world)
    halfway = simulate_replay(replay, ticks=300)
    assert halfway.tick == 300 and world_state_digest(halfway) != world_state_digest(world)


def test_file_layout_matches_the_documented_format(tmp_path):
    path = tmp_path / "tiny.sfr"
    with ReplayWriter(path, 2**40 + 3, endless=True) as w:
        for bits in (0, 16, 0, 63):
            w.record(TickInput.from_bits(bits))
        w.record(5)                                        # plain bits are accepted too
    data = path.read_bytes()
    assert len(data) == 22 + 5 + 8
    magic, version, sim, flags, seed = struct.unpack_from("<8sHHHQ", data)
    assert (magic, version, sim, flags, seed) == (b"SFREPLAY", 1, SIM_RULES_VERSION, 1, 2**40 + 3)
    assert data[22:27] == bytes([0, 16, 0, 63, 5])
    count, crc = struct.unpack_from("<II", data, 27)
    assert count == 5 and crc == zlib.crc32(data[:-4])
    replay = load_replay(path)
    assert replay.endless and replay.seed == 2**40 + 3
    assert [t.to_bits() for t in replay.tick_inputs()] == [0, 16, 0, 63, 5]
    # and a hand-assembled file loads the same way
    raw = load_replay(write_raw(tmp_path / "raw.sfr", inputs=bytes([1, 2, 3]), seed=9))
    assert raw.inputs == b"\x01\x02\x03" and raw.seed == 9 and not raw.endless


def test_empty_recording_round_trips(tmp_path):
    path = tmp_path / "none.sfr"
    ReplayWriter(path, 0).close()
    replay = load_replay(path)
    assert replay.tick_count == 0 and simulate_replay(replay).tick == 0


@pytest.mark.parametrize("cut", [1, 4, 8, 9, 100, 300, 620, 625])
def test_truncated_files_are_rejected(tmp_path, cut):
    path = tmp_path / "cut.sfr"
    record_autopilot_flight(path, ticks=600)
    data = path.read_bytes()
    path.write_bytes(data[:cut])
    with pytest.raises(ReplayError, match="cut.sfr") as info:
        load_replay(path)
    assert "truncated" in str(info.value) or "corrupt" in str(info.value)


@pytest.mark.parametrize("where", [0 + 10, 22 + 123, 22 + 599, 22 + 600, 22 + 603])
def test_edited_files_fail_the_checksum(tmp_path, where):
    path = tmp_path / "edited.sfr"
    record_autopilot_flight(path, ticks=600)
    data = bytearray(path.read_bytes())
    data[where] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(ReplayError, match="edited.sfr"):
        load_replay(path)


def test_an_edited_input_is_reported_as_a_crc_mismatch(tmp_path):
    path = tmp_path / "edit.sfr"
    record_autopilot_flight(path, ticks=100)
    data = bytearray(path.read_bytes())
    data[50] ^= 0x04
    path.write_bytes(bytes(data))
    with pytest.raises(ReplayError, match=r"edit\.sfr.*(CRC|edited)"):
        load_replay(path)


def test_empty_and_foreign_files_are_rejected(tmp_path):
    empty = tmp_path / "empty.sfr"
    empty.write_bytes(b"")
    with pytest.raises(ReplayError, match="empty.sfr.*empty"):
        load_replay(empty)
    png = tmp_path / "picture.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(100))
    with pytest.raises(ReplayError, match="picture.png.*not a SpaceFlight replay"):
        load_replay(png)
    short_foreign = tmp_path / "x.txt"
    short_foreign.write_bytes(b"hi")
    with pytest.raises(ReplayError, match="x.txt.*not a SpaceFlight replay"):
        load_replay(short_foreign)
    with pytest.raises(ReplayError, match="format version 2"):
        load_replay(write_raw(tmp_path / "v2.sfr", version=2))
    with pytest.raises(ReplayError, match="rules version 999"):
        load_replay(write_raw(tmp_path / "rules.sfr", sim=999))
    with pytest.raises(ReplayError, match="unknown flags"):
        load_replay(write_raw(tmp_path / "flags.sfr", flags=6))
    with pytest.raises(ReplayError, match="unknown input byte"):
        load_replay(write_raw(tmp_path / "byte.sfr", inputs=b"\x00\x40"))
    with pytest.raises(ReplayError, match="claims 7 ticks"):
        load_replay(write_raw(tmp_path / "count.sfr", count=7))
    with pytest.raises(ReplayError, match="CRC"):
        load_replay(write_raw(tmp_path / "crc.sfr", fix_crc=False))
    with pytest.raises(ReplayError, match="missing.sfr.*cannot read"):
        load_replay(tmp_path / "missing.sfr")
    assert issubclass(ReplayError, ValueError)


def test_writer_validates_its_arguments(tmp_path):
    with pytest.raises(ValueError):
        ReplayWriter(tmp_path / "a.sfr", -1)
    with pytest.raises(ValueError):
        ReplayWriter(tmp_path / "b.sfr", 2**64)
    w = ReplayWriter(tmp_path / "c.sfr", 1)
    for bad in (64, -1, True, 1.5, "x"):
        with pytest.raises(ValueError):
            w.record(bad)
    w.close()
    w.close()                                              # closing twice is harmless
    with pytest.raises(ValueError):
        w.record(TickInput())
    assert load_replay(tmp_path / "c.sfr").tick_count == 0


def test_digest_sees_every_part_of_the_state():
    base = World(3)
    reference = world_state_digest(base)
    assert len(reference) == 64 and int(reference, 16) >= 0
    assert world_state_digest(World(3)) == reference
    for poke in (lambda w: w.ast_rot.__setitem__((2, 1), 1e-300),
                 lambda w: w.exp_roll.__setitem__(7, 0.5),
                 lambda w: w.las_active.__setitem__(9, True),
                 lambda w: setattr(w, "flash", 5e-324),
                 lambda w: setattr(w, "best_score", 1),
                 lambda w: w.rng.random()):
        w = World(3)
        poke(w)
        assert world_state_digest(w) != reference
    stepped = World(3)
    stepped.step(TickInput())
    assert world_state_digest(stepped) != reference

