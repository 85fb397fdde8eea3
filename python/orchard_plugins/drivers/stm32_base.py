"""STM32 chassis driver over pyserial; framing and kinematics are the C++ device library's.

Every cycle (``rate`` Hz) the driver reads the chassis' frames, updates odometry by the exact arc
of the wheel travel (``_devices.integrate_wheel_travel``), and sends one WHEEL_COMMAND: the last
(v, w) turned into wheel speeds by the inverse of eq. 1 with curvature-keeping saturation
(``_devices.wheel_speeds_from_twist``), or zero when

- the last command is older than ``cmd_timeout`` (or none came since (re)connecting),
- the e-stop is engaged (``set_estop``), or
- the link failed: no valid frame from the chassis for ``link_timeout``.

A serial error closes the port and drops the pending command; the port is reopened every
``reconnect_interval`` and the first frame sent after a reconnect is a zero command, so a stale
command never resumes. The chassis' own watchdog (CONFIG ``chassis_watchdog_ms``) stops the
wheels if this host goes away entirely.

An exception raised by a callback (``on_odom``, ``on_battery``, ``on_status``) or by one cycle is
logged, counted (``stats()["callback_errors"]``, ``["cycle_errors"]``, ``last_callback_error``) and
the worker goes on; a failed cycle also sends zero speed. Should the worker thread die anyway, it
sends zero speed, closes the port and says so: ``connected`` and ``link_ok`` False,
``zero_reason`` and ``worker_error`` "driver thread stopped: ...".
"""
import dataclasses
import logging
import math
import threading
import time

import serial

from .. import _devices
from .worker import ErrorCounter, Worker, WorkerHealth

_base = _devices.base
log = logging.getLogger(__name__)


@dataclasses.dataclass
class BaseParams:
    """Driver parameters (the ROS node's private parameters have the same names)."""

    port: str = "/dev/ttyACM0"
    baud: int = 115200  # [baud]
    track_width: float = 0.42  # [m] B of eq. 1
    max_wheel_speed: float = 1.0  # [m/s] per wheel; commands are scaled down to it
    cmd_timeout: float = 0.5  # [s] older commands are replaced by zero
    rate: float = 20.0  # [Hz] command / read cycle
    ticks_per_meter: float = 2000.0  # [ticks/m] encoder resolution at the wheel
    link_timeout: float = 0.5  # [s] no valid frame from the chassis -> link failed
    reconnect_interval: float = 0.5  # [s]
    chassis_watchdog_ms: int = 300  # [ms] sent in CONFIG at connect

    def __post_init__(self):
        self.validate()

    def validate(self):
        _check_int("baud", self.baud, 1, None)
        _check_int("chassis_watchdog_ms", self.chassis_watchdog_ms, 0, 65535)
        for name in ("track_width", "max_wheel_speed", "cmd_timeout", "rate", "ticks_per_meter",
                     "link_timeout", "reconnect_interval"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise TypeError("%s must be a number, got %r" % (name, v))
            if not (math.isfinite(v) and v > 0):
                raise ValueError("%s must be finite and > 0, got %r" % (name, v))
        limit = self.max_rate()
        if self.rate > limit:
            raise ValueError("rate %g Hz is more than the link can carry at %d baud: at most %.0f Hz "
                             "(one %d-byte WHEEL_COMMAND frame of 10-bit bytes per cycle)"
                             % (self.rate, self.baud, limit, COMMAND_FRAME_BYTES))

    def max_rate(self):
        """[Hz] Highest cycle rate the serial link carries: baud / (10 bits x the bytes of one
        WHEEL_COMMAND frame), 1047 Hz at 115200 baud (8N1: 10 bits a byte)."""
        return self.baud / (10.0 * COMMAND_FRAME_BYTES)


#: [bytes] one WHEEL_COMMAND frame (header + 4-byte payload + CRC), sent every cycle.
COMMAND_FRAME_BYTES = _base.HEADER_SIZE + _base.payload_size(_base.MSG_WHEEL_COMMAND) + _base.CRC_SIZE


def _check_int(name, value, lo, hi):
    """TypeError unless `value` is an int (not a bool), ValueError outside lo..hi."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError("%s must be an integer, got %r" % (name, value))
    if value < lo or (hi is not None and value > hi):
        raise ValueError("%s must be %s, got %r" % (name, ">= %d" % lo if hi is None else "in %d..%d" % (lo, hi), value))


@dataclasses.dataclass
class OdomState:
    x: float = 0.0  # [m]
    y: float = 0.0  # [m]
    yaw: float = 0.0  # [rad]
    v: float = 0.0  # [m/s] measured
    w: float = 0.0  # [rad/s] measured
    stamp: float = 0.0  # [s] time.time() of the wheel state


def _delta32(a, b):
    """a - b of two wrapping int32 counters."""
    d = (a - b) & 0xFFFFFFFF
    return d - (1 << 32) if d >= (1 << 31) else d


class Stm32Base(WorkerHealth):
    """Chassis driver: command watchdog, e-stop, odometry, battery and status, reconnect."""

    def __init__(self, params=None, on_odom=None, on_battery=None, on_status=None, serial_class=serial.Serial,
                 logger=None):
        self.params = params or BaseParams()
        self.params.validate()
        self.on_odom = on_odom
        self.on_battery = on_battery
        self.on_status = on_status
        self.serial_class = serial_class
        self.log = logger or log
        self.decoder = _base.FrameDecoder()
        self.odom = OdomState()
        self.battery = None
        self.status = None
        self.connected = False
        self.link_ok = False
        self.estop = False
        self.reconnects = 0
        self.commands_sent = 0
        self.zero_reason = "no command yet"  # why the last command sent was zero ("" when not)
        self.last_wheel_command = (0, 0)  # [mm/s] last set-points sent
        self.last_error = ""
        self._cmd = None  # (v, w, monotonic time)
        self._lock = threading.Lock()
        self._ser = None
        self._seq = 0
        self._last_rx = None
        self._prev_ticks = None
        self._prev_time_ms = None
        self.errors = ErrorCounter("stm32_base", self.log)
        self._worker = Worker(self._run, "stm32_base", on_crash=self._on_crash, logger=self.log)
        self._next_try = 0.0
        self._sent_estop = None

    # -- public ----------------------------------------------------------------------------
    def set_command(self, v, w):
        """Body twist request (m/s, rad/s); non-finite values count as a stop."""
        with self._lock:
            self._cmd = (float(v), float(w), time.monotonic())

    def set_estop(self, engaged):
        with self._lock:
            self.estop = bool(engaged)

    def start(self):
        self._worker.start()
        return self

    def stop(self):
        """Stop the thread; a last zero command goes out if the port is open."""
        self._worker.stop()
        if self._ser is not None:
            try:
                self._write(_base.WheelCommand(0, 0))
            except (serial.SerialException, OSError):
                pass
        self._close()

    def stats(self):
        d = self.decoder.stats.as_dict()
        d.update(reconnects=self.reconnects, commands_sent=self.commands_sent, **self.error_counts())
        return d

    # -- cycle -----------------------------------------------------------------------------
    def _run(self):
        period = 1.0 / self.params.rate
        next_cycle = time.monotonic()
        stopping = self._worker.stopping
        while not stopping.is_set():
            try:
                self.step()
            except Exception as exc:  # a bug or an unexpected message: count it, stop the wheels, go on
                self.errors.record("cycle", exc)
                self._send_zero("cycle error: %s" % exc)
            next_cycle += period
            delay = next_cycle - time.monotonic()
            if delay < -period:  # fell behind (loaded machine): do not try to catch up
                next_cycle = time.monotonic()
                delay = 0.0
            stopping.wait(max(0.0, delay))

    def step(self):
        """One cycle: (re)connect, read, decide the command, send it. Never raises serial errors."""
        now = time.monotonic()
        if self._ser is None:
            if now < self._next_try:
                return
            self._next_try = now + self.params.reconnect_interval
            try:
                self._connect()
            except (serial.SerialException, OSError) as exc:
                self.last_error = str(exc)
                self.log.debug("stm32_base: cannot open %s: %s", self.params.port, exc)
                return
        try:
            data = self._ser.read(4096)
            if data:
                self._handle_frames(self.decoder.feed(data))
            link_ok = self._last_rx is not None and now - self._last_rx <= self.params.link_timeout
            if link_ok != self.link_ok:
                if link_ok:
                    self.log.info("stm32_base: chassis link up")
                else:
                    self.log.warning("stm32_base: no valid frame from the chassis for %.2f s: sending zero",
                                     self.params.link_timeout)
            self.link_ok = link_ok
            self._send_command(now)
        except (serial.SerialException, OSError) as exc:
            self.last_error = str(exc)
            self.log.error("stm32_base: serial error on %s: %s; wheels commanded to stop, reconnecting",
                           self.params.port, exc)
            self._close()
            self.reconnects += 1

    def _send_zero(self, reason):
        """Best effort zero wheel command (after a failed cycle, or from the dying thread)."""
        self.zero_reason = reason
        if self._ser is None:
            return
        try:
            self._write(_base.WheelCommand(0, 0))
            self.last_wheel_command = (0, 0)
        except (serial.SerialException, OSError):
            pass

    def _on_crash(self, exc):
        reason = self.worker_error or "driver thread stopped"
        self._send_zero(reason)
        self._close()
        self.zero_reason = reason
        self.last_error = reason

    def _connect(self):
        p = self.params
        ser = self.serial_class(port=p.port, baudrate=p.baud, timeout=0, write_timeout=0.2)
        self._ser = ser
        self.connected = True
        ser.reset_input_buffer()
        self.decoder.reset_stream()
        self._prev_ticks = None
        self._prev_time_ms = None
        self._last_rx = None
        self.link_ok = False
        self._sent_estop = None
        with self._lock:
            self._cmd = None  # whatever was pending before the (re)connect is stale
        self._write(_base.WheelCommand(0, 0))
        self._write(_base.Config(p.chassis_watchdog_ms))
        self.log.info("stm32_base: opened %s", p.port)

    def _close(self):
        ser, self._ser = self._ser, None
        self.connected = False
        self.link_ok = False
        with self._lock:
            self._cmd = None
        if ser is not None:
            try:
                ser.close()
            except (serial.SerialException, OSError):
                pass

    def _write(self, message):
        self._ser.write(_base.encode(message, self._seq))
        self._seq = (self._seq + 1) & 0xFF

    def _send_command(self, now):
        with self._lock:
            cmd, estop = self._cmd, self.estop
        if estop != self._sent_estop:
            self._write(_base.EStop(estop))
            self._sent_estop = estop
        reason = ""
        if estop:
            reason = "e-stop"
        elif not self.link_ok:
            reason = "link down"
        elif cmd is None:
            reason = "no command"
        elif now - cmd[2] > self.params.cmd_timeout:
            reason = "command older than cmd_timeout"
        left = right = 0
        if not reason:
            speeds = _devices.wheel_speeds_from_twist(cmd[0], cmd[1], self.params.track_width,
                                                      self.params.max_wheel_speed)
            if speeds.status == _devices.WheelCommandStatus.INVALID_INPUT:
                reason = "invalid command: " + speeds.reason
            else:
                left, right = _mm_s(speeds.left), _mm_s(speeds.right)
        if reason != self.zero_reason:
            if reason:
                self.log.info("stm32_base: commanding zero wheel speeds (%s)", reason)
            self.zero_reason = reason
        self._write(_base.WheelCommand(left, right))
        self.last_wheel_command = (left, right)
        self.commands_sent += 1

    # -- feedback --------------------------------------------------------------------------
    def _handle_frames(self, frames):
        for f in frames:
            m = f.message
            if m is None:
                continue
            self._last_rx = time.monotonic()
            if isinstance(m, _base.WheelState):
                self._odometry(m)
            elif isinstance(m, _base.Battery):
                self.battery = m
                if self.on_battery is not None:
                    self.errors.call("callback", self.on_battery, m)
            elif isinstance(m, _base.StatusReport):
                if self.status is None or m.fault_flags != self.status.fault_flags:
                    if m.fault_flags:
                        self.log.warning("stm32_base: chassis faults 0x%04X", m.fault_flags)
                self.status = m
                if self.on_status is not None:
                    self.errors.call("callback", self.on_status, m)

    def _odometry(self, m):
        p = self.params
        if self._prev_ticks is None or (self._prev_time_ms is not None and _delta32(m.time_ms, self._prev_time_ms) < 0):
            # First state after (re)connecting or a chassis reboot: new tick baseline, no jump.
            self._prev_ticks = (m.left_ticks, m.right_ticks)
        dl = _delta32(m.left_ticks, self._prev_ticks[0]) / p.ticks_per_meter
        dr = _delta32(m.right_ticks, self._prev_ticks[1]) / p.ticks_per_meter
        self._prev_ticks = (m.left_ticks, m.right_ticks)
        self._prev_time_ms = m.time_ms
        o = self.odom
        o.x, o.y, o.yaw = _devices.integrate_wheel_travel(o.x, o.y, o.yaw, dl, dr, p.track_width)
        o.v, o.w = _devices.twist_from_wheel_speeds(m.left_mm_s / 1000.0, m.right_mm_s / 1000.0, p.track_width)
        o.stamp = time.time()
        if self.on_odom is not None:
            self.errors.call("callback", self.on_odom, dataclasses.replace(o))


def _mm_s(v):
    return int(max(-32767, min(32767, round(v * 1000.0))))
