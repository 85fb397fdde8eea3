"""Legacy EXPRESS_SCAN capsules through _devices: exact bytes, the angle formula against a numpy
reference, bad input, and hypothesis fuzzing of the capsule stream."""
import types

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchard_plugins import _devices

_rp = _devices.rplidar
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
EXPRESS_DESC = _rp.encode_descriptor(_rp.known_descriptor(_rp.RESP_EXPRESS_SCAN))
PER = 32


def capsule_run(n, first_q6=0, step_q6=640, seed=0):
    """n capsules step_q6 apart (the first with S), random distances and compensations."""
    rng = np.random.default_rng(seed)
    omega = ((first_q6 + step_q6 * np.arange(n)) % 23040).astype(np.uint16)
    start = np.zeros(n, np.uint8)
    start[0] = 1
    dist = rng.integers(0, 16384, (n, PER)).astype(np.uint16)
    dtheta = rng.integers(-32, 32, (n, PER)).astype(np.int8)
    return omega, start, dist, dtheta, _rp.encode_capsules(omega, start, dist, dtheta)


def reference_samples(omega, dist, dtheta):
    """The protocol's formula written out in numpy: theta_k = omega_i + AngleDiff(omega_i,
    omega_i+1) * k / 32 - dtheta_k, for every capsule that has a successor."""
    span = (omega[1:].astype(int) - omega[:-1].astype(int)) % 23040  # AngleDiff [deg/64]
    k = np.arange(PER)
    raw32 = 32 * omega[:-1, None].astype(int) + span[:, None] * k[None, :]  # [deg/64/32]
    angle = ((raw32 - 256 * dtheta[:-1].astype(int) + 16) % (23040 * 32)) // 32
    return angle.ravel(), dist[:-1].ravel().astype(int) * 4


def test_known_capsule_bytes():
    # 90 deg with S; cabin 0: 1000 mm at dtheta +1 deg, 2000 mm at dtheta -1 deg (see the gtest).
    known = bytes([0xAD, 0x56, 0x80, 0x96, 0xA0, 0x0F, 0x43, 0x1F, 0x88]) + bytes(75)
    assert _rp.capsule_looks_valid(known)
    c = _rp.decode_capsule(known)
    assert (c.start_angle_q6, c.start) == (5760, True)
    assert list(c.distance_mm[:3]) == [1000, 2000, 0] and list(c.dtheta_q3[:3]) == [8, -8, 0]
    dist = np.zeros((1, PER), np.uint16)
    dist[0, :2] = (1000, 2000)
    dtheta = np.zeros((1, PER), np.int8)
    dtheta[0, :2] = (8, -8)
    assert _rp.encode_capsules(np.array([5760]), np.array([1]), dist, dtheta) == known
    assert not _rp.capsule_looks_valid(known[:40] + bytes([known[40] ^ 1]) + known[41:])
    assert not _rp.capsule_looks_valid(known[:83])


def test_request_and_firmware_rule():
    assert _rp.encode_request(_rp.CMD_EXPRESS_SCAN, _rp.express_scan_payload()) == bytes.fromhex("a5820500000000" "0022")
    assert _rp.EXPRESS_MIN_FIRMWARE == (1, 17)
    info = _rp.DeviceInfo()
    info.firmware_major, info.firmware_minor = 1, 16
    assert not info.supports_express_scan
    info.firmware_minor = 17
    assert info.supports_express_scan
    assert _rp.angle_diff_q6(22720, 320) == 640


@pytest.mark.parametrize("first_q6", [0, 20000])
def test_decoder_matches_the_formula(first_q6):
    omega, start, dist, dtheta, data = capsule_run(50, first_q6=first_q6)
    dec = _rp.Decoder()
    out = dec.feed(EXPRESS_DESC + data)
    assert dec.in_express_stream
    angle, dist_q2 = reference_samples(omega, dist, dtheta)
    np.testing.assert_array_equal(out.samples["angle_q6"], angle)
    np.testing.assert_array_equal(out.samples["distance_q2"], dist_q2)
    np.testing.assert_array_equal(out.samples["quality"], np.where(dist_q2 > 0, _rp.EXPRESS_QUALITY, 0))
    s = dec.stats
    assert (s.capsules, s.express_samples, s.samples, s.bytes_dropped) == (50, 49 * PER, 49 * PER, 0)
    # exactly one start flag per crossing of 0 deg of the raw angle (50 * 10 deg = 500 deg)
    assert out.samples["start"].sum() == (1 if first_q6 == 0 else 2)


def test_bad_inputs_raise_value_error():
    with pytest.raises(ValueError, match="84 bytes"):
        _rp.decode_capsule(bytes(83))
    with pytest.raises(ValueError, match="shape"):
        _rp.encode_capsules(np.zeros(1, int), np.zeros(1, int), np.zeros((1, 31), np.uint16), np.zeros((1, 32), np.int8))
    with pytest.raises(ValueError, match="integer"):
        _rp.encode_capsules(np.zeros(1, np.uint16), np.zeros(1, np.uint8), np.zeros((1, 32)), np.zeros((1, 32), np.int8))
    with pytest.raises(ValueError, match="same number"):
        _rp.encode_capsules(np.zeros(2, np.uint16), np.zeros(1, np.uint8), np.zeros((1, 32), np.uint16),
                            np.zeros((1, 32), np.int8))
    with pytest.raises(ValueError, match="itemsize"):
        _rp.capsule_looks_valid(np.zeros(84, np.uint16))


def accounted(dec, out):
    """Every byte fed is a descriptor, a SCAN sample, a capsule, a payload, dropped or pending."""
    s = dec.stats
    used = (7 * s.descriptors + 5 * (s.samples - s.express_samples) + 84 * s.capsules +
            sum(len(r.payload) for r in out.responses))
    return used + s.bytes_dropped + dec.pending == s.bytes_in


@FUZZ
@given(st.binary(max_size=3000))
def test_fuzz_express_stream_random_bytes(data):
    dec = _rp.Decoder()
    out = dec.feed(EXPRESS_DESC + data)
    assert accounted(dec, out)
    s = dec.stats
    assert len(out.samples) == s.samples and s.express_samples % PER == 0
    assert np.all(out.samples["angle_q6"] < 23040)
    # A random capsule (1 in 65536 offsets) is never emitted unless a second one follows it.
    assert s.express_samples <= PER * max(0, s.capsules - 1)


@FUZZ
@given(st.binary(max_size=120), st.integers(0, 19), st.integers(0, 83), st.integers(1, 200))
def test_fuzz_express_recovers_after_garbage(garbage, where, offset, chunk):
    omega, start, dist, dtheta, data = capsule_run(20, seed=where)
    angle, dist_q2 = reference_samples(omega, dist, dtheta)
    cut = 84 * where + offset
    stream = EXPRESS_DESC + data[:cut] + garbage + data[cut:]
    dec = _rp.Decoder()
    got = np.concatenate([dec.feed(stream[i:i + chunk]).samples for i in range(0, len(stream), chunk)])
    assert accounted(dec, types.SimpleNamespace(responses=[]))  # no responses in this stream
    clean = set(zip(angle.tolist(), dist_q2.tolist()))
    rows = list(zip(got["angle_q6"].tolist(), got["distance_q2"].tolist()))
    # Constant spans, so even a capsule finished with the estimated span is exact: every sample
    # is a clean one, and at most the capsule the garbage split is missing (plus capsule 0 when
    # the break follows it: the first capsule of a stream has no span to estimate one from).
    assert set(rows) <= clean
    assert len(rows) >= len(angle) - PER * (2 if where <= 1 else 1)
    if not garbage:
        assert len(rows) == len(angle) and dec.stats.bytes_dropped == 0


@FUZZ
@given(st.integers(1, 18), st.integers(0, 83), st.integers(0, 7))
def test_fuzz_express_single_bit_flip_costs_one_capsule(where, byte, bit):
    omega, start, dist, dtheta, data = capsule_run(20, seed=where)
    angle, dist_q2 = reference_samples(omega, dist, dtheta)
    broken = bytearray(data)
    broken[84 * where + byte] ^= 1 << bit
    dec = _rp.Decoder()
    got = dec.feed(EXPRESS_DESC + bytes(broken)).samples
    s = dec.stats
    # Any single flipped bit changes the XOR of bytes 2..83 or the checksum nibbles.
    assert s.capsule_failures == 1 and s.bytes_dropped == 84
    assert len(got) == len(angle) - PER
    keep = np.ones(len(angle), bool)
    keep[PER * where:PER * (where + 1)] = False
    # The capsule before the broken one spans two capsule slots, halved: equal to 640 here.
    np.testing.assert_array_equal(got["angle_q6"], angle[keep])
    np.testing.assert_array_equal(got["distance_q2"], dist_q2[keep])


def test_benchmark_script_prints_the_express_rows(capsys):
    import runpy

    bench = runpy.run_path(str(__import__("pathlib").Path(__file__).parents[2] / "bench" / "bench_protocols.py"))
    assert bench["main"](["--reps", "1", "--samples", "3200", "--paced", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "rplidar express decoder, 210 B chunks" in out and "EXPRESS_SCAN at 4000 samples/s" in out
