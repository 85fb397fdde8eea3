"""The device codecs through _devices: exact bytes, bad input, and hypothesis fuzzing."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchard_plugins import _devices

_rp = _devices.rplidar
_base = _devices.base
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def revolution_bytes(n=360, seed=0):
    rng = np.random.default_rng(seed)
    angle = np.round(np.arange(n) * 360.0 / n * 64).astype(np.uint16)
    dist = rng.integers(600, 48000, n).astype(np.uint16)
    quality = rng.integers(0, 64, n).astype(np.uint8)
    start = np.zeros(n, np.uint8)
    start[0] = 1
    return angle, dist, quality, start, _rp.encode_samples(angle, dist, quality, start)


SCAN_DESC = _rp.encode_descriptor(_rp.known_descriptor(_rp.RESP_SCAN))
EXPRESS_DESC = _rp.encode_descriptor(_rp.known_descriptor(_rp.RESP_EXPRESS_SCAN))


# -- RPLIDAR ---------------------------------------------------------------------------------
def test_sample_bytes_and_roundtrip():
    out = _rp.encode_samples(np.array([5760], np.uint16), np.array([4000], np.uint16),
                             np.array([15], np.uint8), np.array([1], np.uint8))
    assert out == bytes([0x3D, 0x01, 0x2D, 0xA0, 0x0F])
    a, d, q, s, data = revolution_bytes()
    samples = _rp.Decoder().feed(SCAN_DESC + data + data[:5]).samples  # one more releases the last
    assert samples.dtype == _rp.SAMPLE_DTYPE
    np.testing.assert_array_equal(samples["angle_q6"][:360], a)
    np.testing.assert_array_equal(samples["distance_q2"][:360], d)
    np.testing.assert_array_equal(samples["quality"][:360], q)
    np.testing.assert_array_equal(samples["start"][:360], s)


def test_requests_and_payloads():
    assert _rp.encode_request(_rp.CMD_GET_HEALTH) == b"\xa5\x52"
    assert _rp.encode_request(_rp.CMD_EXPRESS_SCAN, b"\0" * 5) == b"\xa5\x82\x05\x00\x00\x00\x00\x00\x22"
    health = _rp.parse_health(_rp.encode_health(_rp.DeviceHealth(_rp.HealthStatus.ERROR, 0x8001)))
    assert health.status == _rp.HealthStatus.ERROR and health.error_code == 0x8001
    assert _rp.parse_health(b"\x07\x00\x00") is None
    assert _rp.parse_info(b"\x00" * 19) is None
    reqs = _rp.RequestDecoder().feed(b"\x00\xa5\x25\xa5\x20")
    assert [r.command for r in reqs] == [_rp.CMD_STOP, _rp.CMD_SCAN]


def test_bad_inputs_raise_value_error():
    with pytest.raises(ValueError, match="itemsize"):
        _rp.Decoder().feed(np.zeros(4, np.uint16))
    with pytest.raises(ValueError, match="contiguous"):
        _rp.Decoder().feed(memoryview(bytes(10))[::2])
    with pytest.raises(ValueError, match="SAMPLE_DTYPE"):
        _rp.build_scan(np.zeros(10))
    with pytest.raises(ValueError, match="same length"):
        _rp.encode_samples(np.zeros(3, np.uint16), np.zeros(2, np.uint16), np.zeros(3, np.uint8),
                           np.zeros(3, np.uint8))
    with pytest.raises(ValueError, match="integer"):
        _rp.encode_samples(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    p = _rp.ScanBuildParams()
    p.range_max = -1.0
    with pytest.raises(ValueError):
        p.validate()


def test_build_scan_conventions():
    a, d, q, s, data = revolution_bytes()
    samples = _rp.Decoder().feed(SCAN_DESC + data + data[:5]).samples[:360]
    scan = _rp.build_scan(samples)
    assert scan.status == _rp.ScanStatus.OK
    assert scan.angle_max == pytest.approx(np.pi)
    assert scan.angle_increment == pytest.approx(np.radians(1.0))
    assert scan.ranges.dtype == np.float32 and len(scan.ranges) == 360
    # device angle i deg -> ROS angle pi - i deg -> index 359 - i
    np.testing.assert_allclose(scan.ranges[::-1], d / 4000.0, rtol=1e-6)
    empty = _rp.build_scan(np.zeros(0, _rp.SAMPLE_DTYPE))
    assert empty.status == _rp.ScanStatus.TOO_FEW_SAMPLES and empty.reason


@FUZZ
@given(st.binary(max_size=2000))
def test_fuzz_rplidar_decoder_random_bytes(data):
    for prefix in (b"", SCAN_DESC, EXPRESS_DESC):
        dec = _rp.Decoder()
        out = dec.feed(prefix + data)
        st_ = dec.stats
        assert st_.bytes_in == len(prefix) + len(data)
        assert len(out.samples) == st_.samples
        consumed = (7 * st_.descriptors + 5 * (st_.samples - st_.express_samples) + 84 * st_.capsules +
                    sum(len(r.payload) for r in out.responses))
        assert consumed + st_.bytes_dropped + dec.pending == st_.bytes_in
        assert np.all(out.samples["angle_q6"] < 23040)
        assert np.all(out.samples["quality"] < 64)


@FUZZ
@given(st.binary(max_size=64), st.integers(0, 359), st.integers(1, 64))
def test_fuzz_rplidar_recovers_after_garbage(garbage, where, chunk):
    a, d, q, s, data = revolution_bytes(360, seed=where)
    # garbage inside revolution 1, then a clean revolution 2 and one sample to release the last
    stream = SCAN_DESC + data[: where * 5] + garbage + data[where * 5:] + data + data[:5]
    dec = _rp.Decoder()
    parts = [dec.feed(stream[i:i + chunk]).samples for i in range(0, len(stream), chunk)]
    got = np.concatenate(parts)
    # The decoder is back in sync well before the end: the last 300 samples are exact.
    np.testing.assert_array_equal(got["angle_q6"][-300:], a[-300:])
    np.testing.assert_array_equal(got["distance_q2"][-300:], d[-300:])
    assert len(got) <= 720 + len(garbage) // 5
    if not garbage:
        assert len(got) == 720 and dec.stats.bytes_dropped == 0


# -- STM32 base ------------------------------------------------------------------------------
def test_crc_and_exact_frame():
    assert _base.crc16_ccitt_false(b"123456789") == 0x29B1
    assert _base.encode(_base.WheelCommand(100, -100), 7) == bytes.fromhex("aa550401076400 9cff29c2".replace(" ", ""))


def test_every_message_roundtrips():
    msgs = [_base.WheelCommand(-5, 7), _base.Heartbeat(123), _base.EStop(True), _base.Config(250),
            _base.WheelState(1, -2, 3, -4, 5), _base.Battery(24000, -10, 50), _base.StatusReport(9, 3, 2, 1)]
    stream = b"".join(_base.encode(m, i) for i, m in enumerate(msgs))
    frames = _base.FrameDecoder().feed(stream)
    assert [f.seq for f in frames] == list(range(len(msgs)))
    for m, f in zip(msgs, frames):
        assert type(f.message) is type(m)
        assert _base.parse_message(f.type, f.payload) is not None
    assert frames[4].message.left_ticks == -2 and frames[6].message.fault_flags == 3
    assert frames[2].message.engaged is True


def test_encode_frame_refuses_payloads_over_the_protocol_maximum():
    assert len(_base.encode_frame(0x70, 0, bytes(_base.MAX_PAYLOAD))) == _base.MAX_PAYLOAD + 7
    with pytest.raises(ValueError, match="65 bytes exceeds the protocol's maximum of 64"):
        _base.encode_frame(0x70, 0, bytes(65))


def test_unknown_and_malformed_frames():
    dec = _base.FrameDecoder()
    frames = dec.feed(_base.encode_frame(0x70, 0, b"abc") + _base.encode_frame(_base.MSG_BATTERY, 1, b"\x00"))
    assert [f.message for f in frames] == [None, None]
    assert dec.stats.unknown_types == 1 and dec.stats.payload_errors == 1
    with pytest.raises(TypeError):
        _base.WheelCommand(40000, 0)  # does not fit int16


@FUZZ
@given(st.binary(max_size=2000))
def test_fuzz_base_decoder_random_bytes(data):
    dec = _base.FrameDecoder()
    frames = dec.feed(data)
    s = dec.stats
    assert s.bytes_in == len(data) and s.frames == len(frames)
    consumed = sum(7 + len(f.payload) for f in frames)
    assert consumed + s.bytes_dropped + dec.pending == len(data)
    for f in frames:
        assert len(f.payload) <= _base.MAX_PAYLOAD


@FUZZ
@given(st.binary(max_size=80), st.binary(max_size=80), st.integers(1, 9))
def test_fuzz_base_frames_survive_garbage(before, between, chunk):
    a = _base.encode(_base.WheelState(1, 2, 3, 4, 5), 1)
    b = _base.encode(_base.Battery(24000, 100, 90), 2)
    stream = before + a + between + b + b"\x00" * 80  # trailing bytes flush any false long frame
    dec = _base.FrameDecoder()
    frames = []
    for i in range(0, len(stream), chunk):
        frames += dec.feed(stream[i:i + chunk])
    kinds = [type(f.message).__name__ for f in frames if f.message is not None]
    assert "Battery" in kinds


# -- diff drive ------------------------------------------------------------------------------
def test_diff_drive_helpers():
    s = _devices.wheel_speeds_from_twist(0.3, 1.0, 0.42, 1.0)
    assert (s.left, s.right) == pytest.approx((0.09, 0.51))
    assert s.status == _devices.WheelCommandStatus.OK
    s = _devices.wheel_speeds_from_twist(2.0, 0.0, 0.42, 1.0)
    assert (s.left, s.right, s.scale) == pytest.approx((1.0, 1.0, 0.5))
    assert s.status == _devices.WheelCommandStatus.SATURATED
    s = _devices.wheel_speeds_from_twist(float("inf"), 0.0, 0.42, 1.0)
    assert s.status == _devices.WheelCommandStatus.INVALID_INPUT
    with pytest.raises(ValueError, match="track_width"):
        _devices.wheel_speeds_from_twist(0.1, 0.0, -0.42, 1.0)
    assert _devices.twist_from_wheel_speeds(0.09, 0.51, 0.42) == pytest.approx((0.3, 1.0))
    x, y, yaw = _devices.integrate_arc(0.0, 0.0, 0.0, 1.0, np.pi / 2, 1.0)
    assert (x, y, yaw) == pytest.approx((2 / np.pi, 2 / np.pi, np.pi / 2))
    assert _devices.integrate_wheel_travel(0, 0, 0, 0.1, 0.1, 0.42) == pytest.approx((0.1, 0.0, 0.0))
