"""RPLIDAR A1 driver over pyserial; the byte codec is the C++ device library's
(``_devices.rplidar``).

Start sequence: open the port, STOP, health check (GET_HEALTH; an ERROR status gets one RESET
and a second check, then the driver gives up on this connection and retries later), GET_INFO,
motor on (DTR cleared), then EXPRESS_SCAN or SCAN (``scan_mode``). With ``scan_mode`` "auto"
the driver asks for legacy EXPRESS_SCAN when GET_INFO reports firmware 1.17 or later (the rule
of Slamtec's SDK, which the common rplidar_ros driver uses), and falls back to SCAN when the
device does not answer with an express descriptor within ``response_timeout`` (or answers with
another one); the fall back is remembered for that device (by the serial number of GET_INFO),
so restarts and reconnects go straight to SCAN until another device answers on the port.

Samples (from either mode: the core decodes both) are cut into revolutions at the start flag
and handed to ``on_scan(Revolution)``. No samples for ``scan_timeout`` restarts the scan; a
serial error (unplugged device) closes the port, and the driver reopens it every
``reconnect_interval``. A port that refuses the DTR ioctl (a pty, some adapters) is logged once
and otherwise ignored: the motor is then not under the driver's control.

An exception raised by ``on_scan`` is logged and counted (``stats()["callback_errors"]``) and the
scan goes on; an unexpected exception in the worker loop is counted (``["cycle_errors"]``) and
handled like a serial error (close, reconnect). Should the worker thread die anyway, it stops
the device, closes the port and says so: ``connected`` and ``scanning`` False, ``worker_error``
and ``last_error`` "driver thread stopped: ...".
"""
import dataclasses
import logging
import time

import numpy as np
import serial

from .. import _devices
from .worker import ErrorCounter, Worker, WorkerHealth

_rp = _devices.rplidar
log = logging.getLogger(__name__)

START_MAX_ANGLE_Q6 = 30 * 64  # [deg/64] a revolution's first sample lies within 30 deg of 0
SCAN_MODES = ("auto", "standard", "express")



class LidarError(RuntimeError):
    """A request got no (valid) answer, or the device reports an error."""


@dataclasses.dataclass
class LidarParams:
    """Driver parameters (the ROS node's private parameters have the same names)."""

    serial_port: str = "/dev/ttyUSB0"
    serial_baudrate: int = 115200  # [baud]
    response_timeout: float = 1.0  # [s] wait for a descriptor and response
    scan_timeout: float = 1.0  # [s] no sample for this long -> restart the scan
    reconnect_interval: float = 0.5  # [s] between attempts to reopen the port
    read_size: int = 4096  # [bytes] per read
    spin_up_time: float = 1.0  # [s] after SCAN before the no-sample timeout starts counting
    scan_mode: str = "auto"  # "auto" (express when the firmware has it), "standard", "express"

    def validate(self):
        if isinstance(self.serial_baudrate, bool) or not isinstance(self.serial_baudrate, int):
            raise TypeError("serial_baudrate must be an integer, got %r" % (self.serial_baudrate,))
        if self.serial_baudrate <= 0:
            raise ValueError("serial_baudrate must be > 0")
        if self.scan_mode not in SCAN_MODES:
            raise ValueError("scan_mode must be one of %s, got %r" % (", ".join(SCAN_MODES), self.scan_mode))
        for name in ("response_timeout", "scan_timeout", "reconnect_interval", "spin_up_time"):
            if not getattr(self, name) > 0:
                raise ValueError("%s must be > 0" % name)


@dataclasses.dataclass
class Revolution:
    """One revolution of samples (structured array of ``_devices.rplidar.SAMPLE_DTYPE``)."""

    samples: np.ndarray
    stamp: float  # [s] wall-clock (time.time) estimate of the first sample
    scan_time: float  # [s] duration of the revolution


class RplidarA1(WorkerHealth):
    """RPLIDAR A1 driver: health check, scanning thread, revolution callback, reconnect."""

    def __init__(self, params=None, on_scan=None, serial_class=serial.Serial, logger=None):
        self.params = params or LidarParams()
        self.params.validate()
        self.on_scan = on_scan
        self.serial_class = serial_class
        self.log = logger or log
        self.decoder = _rp.Decoder()
        self.info = None
        self.health = None
        self.connected = False
        self.scanning = False
        self.reconnects = 0
        self.scan_restarts = 0
        self.revolutions = 0
        self.express_fallbacks = 0
        self.scan_mode_active = None  # "standard" or "express" while scanning
        self.last_error = ""
        self._ser = None
        self.errors = ErrorCounter("rplidar", self.log)
        self._worker = Worker(self._run, "rplidar", on_crash=self._on_crash, logger=self.log)
        self._dtr_warned = False
        self._express_refused_by = ()  # serial numbers (hex) of devices that refused EXPRESS_SCAN
        self._rev = []  # sample arrays of the revolution being built
        self._rev_t0 = None  # [s] monotonic time of its first sample
        self._period = None  # [s] smoothed revolution period
        self._started_rev = False

    # -- public ----------------------------------------------------------------------------
    def start(self):
        self._worker.start()
        return self

    def stop(self):
        self._worker.stop()
        self._close(stop_device=True)

    def stats(self):
        d = self.decoder.stats.as_dict()
        d.update(reconnects=self.reconnects, scan_restarts=self.scan_restarts, revolutions=self.revolutions,
                 express_fallbacks=self.express_fallbacks, **self.error_counts())
        return d

    def _on_crash(self, exc):
        self.last_error = self.worker_error or "driver thread stopped"
        self._close(stop_device=True)

    # -- device requests -------------------------------------------------------------------
    def _open(self):
        p = self.params
        ser = self.serial_class(port=None, baudrate=p.serial_baudrate, timeout=0.02, write_timeout=0.5)
        ser.port = p.serial_port
        # pyserial's open() sets DTR itself and lets any error but ENOTTY / EINVAL abort the
        # open; with dsrdtr set it leaves DTR alone (dsrdtr has no other effect on POSIX), and
        # the driver sets it right after through _set_motor, which tolerates a refusing port.
        ser.dsrdtr = True
        ser.open()
        self._set_motor(False, ser)  # motor held off (DTR asserted) until the scan starts
        self._ser = ser
        self.connected = True
        self.decoder.reset_stream()

    def _close(self, stop_device=False):
        ser, self._ser = self._ser, None
        self.connected = False
        self.scanning = False
        self.scan_mode_active = None
        if ser is None:
            return
        if stop_device:
            try:
                ser.write(_rp.encode_request(_rp.CMD_STOP))
                self._set_motor(False, ser)
            except (serial.SerialException, OSError):
                pass
        try:
            ser.close()
        except (serial.SerialException, OSError):
            pass

    def _set_motor(self, on, ser=None):
        """DTR cleared spins the A1's motor. A port that refuses the ioctl (ENOTTY on a pty, an
        adapter without modem lines, a driver raising ValueError) is logged once, never raised."""
        ser = ser or self._ser
        try:
            ser.dtr = not on  # DTR asserted stops the A1's motor
        except (OSError, ValueError, serial.SerialException) as exc:
            if not self._dtr_warned:
                self.log.warning("rplidar: cannot set DTR on %s (%s): motor control unavailable",
                                 self.params.serial_port, exc)
                self._dtr_warned = True

    def _send_stop(self):
        self._ser.write(_rp.encode_request(_rp.CMD_STOP))
        time.sleep(0.005)  # the A1 needs >= 1 ms after STOP before the next request
        self._ser.reset_input_buffer()
        self.decoder.reset_stream()
        self.scanning = False
        self.scan_mode_active = None

    def request(self, command, response_type):
        """Send a request and return the payload of its single response; LidarError on timeout."""
        self.decoder.reset_stream()
        self._ser.write(_rp.encode_request(command))
        deadline = time.monotonic() + self.params.response_timeout
        while time.monotonic() < deadline:
            data = self._ser.read(self.params.read_size)
            if not data:
                continue
            out = self.decoder.feed(data)
            for r in out.responses:
                if r.type == response_type:
                    return r.payload
        raise LidarError("no answer to request 0x%02X within %.2f s" % (command, self.params.response_timeout))

    def check_health(self):
        """GET_HEALTH, with one RESET when the device reports ERROR. Raises LidarError."""
        for attempt in range(2):
            health = _rp.parse_health(self.request(_rp.CMD_GET_HEALTH, _rp.RESP_HEALTH))
            if health is None:
                raise LidarError("malformed health response")
            self.health = health
            if health.status != _rp.HealthStatus.ERROR:
                if health.status == _rp.HealthStatus.WARNING:
                    self.log.warning("rplidar: health WARNING (error code 0x%04X)", health.error_code)
                return health
            self.log.error("rplidar: health ERROR (error code 0x%04X)%s", health.error_code,
                           ", resetting" if attempt == 0 else "")
            if attempt == 0:
                self._ser.write(_rp.encode_request(_rp.CMD_RESET))
                time.sleep(0.5)  # boot time; the banner it prints is skipped by the decoder
                self._ser.reset_input_buffer()
        raise LidarError("device health ERROR persists after a reset (code 0x%04X)" % health.error_code)

    def _serial_hex(self):
        return self.info.serial_hex if self.info is not None else None

    def _want_express(self):
        mode = self.params.scan_mode
        if mode == "standard" or self._serial_hex() in self._express_refused_by:
            return False
        if mode == "express":
            return True
        return self.info is not None and self.info.supports_express_scan

    def _start_scan(self):
        self._send_stop()
        self.check_health()
        self.info = None
        info = _rp.parse_info(self.request(_rp.CMD_GET_INFO, _rp.RESP_INFO))
        if info is not None:
            self.info = info
            self.log.info("rplidar: model 0x%02X firmware %d.%02d hardware %d serial %s", info.model,
                          info.firmware_major, info.firmware_minor, info.hardware, info.serial_hex)
        self._set_motor(True)
        self._rev, self._rev_t0, self._started_rev = [], None, False
        if not (self._want_express() and self._start_express()):
            self.decoder.reset_stream()
            self._ser.write(_rp.encode_request(_rp.CMD_SCAN))
            self.scan_mode_active = "standard"
        self.scanning = True
        self._last_sample = time.monotonic() + self.params.spin_up_time

    def _start_express(self):
        """EXPRESS_SCAN; True when the express descriptor came back. Samples that arrive with it
        are kept. On no answer (or another descriptor) the device is stopped and False returned."""
        self.decoder.reset_stream()
        self._ser.write(_rp.encode_request(_rp.CMD_EXPRESS_SCAN, _rp.express_scan_payload()))
        deadline = time.monotonic() + self.params.response_timeout
        other = None
        while time.monotonic() < deadline and other is None:
            data = self._ser.read(self.params.read_size)
            if not data:
                continue
            out = self.decoder.feed(data)
            for d in out.descriptors:
                if d.type == _rp.RESP_EXPRESS_SCAN:
                    self.scan_mode_active = "express"
                    if len(out.samples):
                        self._add_samples(out.samples, time.monotonic())
                    return True
                other = d
        self.express_fallbacks += 1
        self._express_refused_by += (self._serial_hex(),)
        self.log.warning("rplidar: EXPRESS_SCAN %s; falling back to SCAN",
                         "answered with data type 0x%02X" % other.type if other is not None
                         else "not answered within %.2f s" % self.params.response_timeout)
        self._send_stop()
        return False

    # -- thread ----------------------------------------------------------------------------
    def _run(self):
        next_try = 0.0
        stopping = self._worker.stopping
        while not stopping.is_set():
            if self._ser is None:
                now = time.monotonic()
                if now < next_try:
                    stopping.wait(min(0.05, next_try - now))
                    continue
                next_try = now + self.params.reconnect_interval
                try:
                    self._open()
                    self._start_scan()
                    self.log.info("rplidar: scanning on %s", self.params.serial_port)
                except (serial.SerialException, OSError, LidarError) as exc:
                    self.last_error = str(exc)
                    self.log.warning("rplidar: start on %s failed: %s", self.params.serial_port, exc)
                    self._close()
                    self.reconnects += 1
                except Exception as exc:  # unexpected: count it, and retry like a failed start
                    self.errors.record("cycle", exc)
                    self.last_error = str(exc)
                    self._close(stop_device=True)
                    self.reconnects += 1
                continue
            try:
                self._read_once()
            except (serial.SerialException, OSError) as exc:
                self.last_error = str(exc)
                self.log.error("rplidar: serial error on %s: %s; reconnecting", self.params.serial_port, exc)
                self._close()
                self.reconnects += 1
                next_try = time.monotonic() + self.params.reconnect_interval
            except LidarError as exc:
                self.last_error = str(exc)
                self.log.error("rplidar: %s; reconnecting", exc)
                self._close()
                self.reconnects += 1
            except Exception as exc:  # unexpected: count it, and reconnect like a serial error
                self.errors.record("cycle", exc)
                self.last_error = str(exc)
                self._close(stop_device=True)
                self.reconnects += 1
                next_try = time.monotonic() + self.params.reconnect_interval

    def _read_once(self):
        data = self._ser.read(self.params.read_size)
        now = time.monotonic()
        if data:
            samples = self.decoder.feed(data).samples
            if len(samples):
                self._last_sample = now
                self._add_samples(samples, now)
        if now - self._last_sample > self.params.scan_timeout:
            self.scan_restarts += 1
            self.log.warning("rplidar: no samples for %.1f s, restarting the scan", now - self._last_sample)
            self._start_scan()  # LidarError when the device does not answer at all

    def _add_samples(self, samples, now):
        starts = np.flatnonzero(samples["start"])
        pos = 0
        for s in starts:
            if not self._plausible_start(samples, s):
                continue
            if self._started_rev and s > pos:
                self._rev.append(samples[pos:s])
            if self._started_rev:
                self._emit(now)
            self._started_rev = True
            self._rev = []
            self._rev_t0 = now
            pos = s
        if self._started_rev and pos < len(samples):
            self._rev.append(samples[pos:])

    def _plausible_start(self, samples, i):
        """SCAN: a start flag opens a revolution only near 0 deg and after the previous sample
        passed 180 deg; a misaligned sample decoded during a resync cannot split a revolution.
        EXPRESS_SCAN: the core sets the flag where the raw (uncompensated) angle of checksummed
        capsules wraps, which is trusted as is (the compensated angles around it may already
        have wrapped a few samples earlier)."""
        if self.scan_mode_active == "express":
            return True
        if samples["angle_q6"][i] >= START_MAX_ANGLE_Q6:
            return False
        if i > 0:
            prev = samples["angle_q6"][i - 1]
        elif self._rev:
            prev = self._rev[-1]["angle_q6"][-1]
        else:
            return True
        return prev >= 180 * 64

    def _emit(self, now):
        samples = np.concatenate(self._rev) if self._rev else np.zeros(0, _rp.SAMPLE_DTYPE)
        duration = now - self._rev_t0
        self._period = duration if self._period is None else 0.8 * self._period + 0.2 * duration
        self.revolutions += 1
        if self.on_scan is not None and len(samples) > 1:
            stamp = time.time() - (time.monotonic() - self._rev_t0)
            self.errors.call("callback", self.on_scan, Revolution(samples=samples, stamp=stamp, scan_time=self._period))

