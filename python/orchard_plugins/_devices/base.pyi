"""
STM32 chassis framed protocol (CRC-16/CCITT-FALSE)
"""
from __future__ import annotations
import typing
import typing_extensions
__all__: list[str] = ['Battery', 'CRC_SIZE', 'Config', 'DecoderStats', 'EStop', 'FAULT_COMMAND_CLIPPED', 'FAULT_ESTOP', 'FAULT_LEFT_MOTOR', 'FAULT_OVER_CURRENT', 'FAULT_OVER_TEMPERATURE', 'FAULT_RIGHT_MOTOR', 'FAULT_UNDER_VOLTAGE', 'FAULT_WATCHDOG', 'Frame', 'FrameDecoder', 'HEADER_SIZE', 'Heartbeat', 'MAX_PAYLOAD', 'MSG_BATTERY', 'MSG_CONFIG', 'MSG_ESTOP', 'MSG_HEARTBEAT', 'MSG_STATUS', 'MSG_WHEEL_COMMAND', 'MSG_WHEEL_STATE', 'SOF1', 'SOF2', 'StatusReport', 'WheelCommand', 'WheelState', 'crc16_ccitt_false', 'encode', 'encode_frame', 'parse_message', 'payload_size']
class WheelCommand:
    """
    host -> chassis wheel set-points
    """
    def __init__(self, left_mm_s: typing.SupportsInt | typing.SupportsIndex = 0, right_mm_s: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def left_mm_s(self) -> int:
        """
        [mm/s]
        """
    @left_mm_s.setter
    def left_mm_s(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def right_mm_s(self) -> int:
        """
        [mm/s]
        """
    @right_mm_s.setter
    def right_mm_s(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class Heartbeat:
    """
    host keep-alive
    """
    def __init__(self, host_time_ms: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def host_time_ms(self) -> int:
        """
        [ms]
        """
    @host_time_ms.setter
    def host_time_ms(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class EStop:
    """
    host emergency stop request
    """
    engaged: bool
    def __init__(self, engaged: bool = False) -> None:
        ...
class Config:
    """
    host configuration
    """
    def __init__(self, watchdog_ms: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def watchdog_ms(self) -> int:
        """
        [ms] 0 = firmware default
        """
    @watchdog_ms.setter
    def watchdog_ms(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class WheelState:
    """
    chassis wheel feedback
    """
    def __init__(self, time_ms: typing.SupportsInt | typing.SupportsIndex = 0, left_ticks: typing.SupportsInt | typing.SupportsIndex = 0, right_ticks: typing.SupportsInt | typing.SupportsIndex = 0, left_mm_s: typing.SupportsInt | typing.SupportsIndex = 0, right_mm_s: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def left_mm_s(self) -> int:
        """
        [mm/s]
        """
    @left_mm_s.setter
    def left_mm_s(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def left_ticks(self) -> int:
        """
        [ticks] cumulative
        """
    @left_ticks.setter
    def left_ticks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def right_mm_s(self) -> int:
        """
        [mm/s]
        """
    @right_mm_s.setter
    def right_mm_s(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def right_ticks(self) -> int:
        """
        [ticks] cumulative
        """
    @right_ticks.setter
    def right_ticks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def time_ms(self) -> int:
        """
        [ms]
        """
    @time_ms.setter
    def time_ms(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class Battery:
    """
    chassis battery report
    """
    def __init__(self, voltage_mv: typing.SupportsInt | typing.SupportsIndex = 0, current_ma: typing.SupportsInt | typing.SupportsIndex = 0, percentage: typing.SupportsInt | typing.SupportsIndex = 255) -> None:
        ...
    @property
    def current_ma(self) -> int:
        """
        [mA] positive = discharging
        """
    @current_ma.setter
    def current_ma(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def percentage(self) -> int:
        """
        [%] 255 = unknown
        """
    @percentage.setter
    def percentage(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def voltage_mv(self) -> int:
        """
        [mV]
        """
    @voltage_mv.setter
    def voltage_mv(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class StatusReport:
    """
    chassis status heartbeat
    """
    def __init__(self, uptime_ms: typing.SupportsInt | typing.SupportsIndex = 0, fault_flags: typing.SupportsInt | typing.SupportsIndex = 0, rx_crc_errors: typing.SupportsInt | typing.SupportsIndex = 0, rx_frames: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def fault_flags(self) -> int:
        """
        FAULT_* bits
        """
    @fault_flags.setter
    def fault_flags(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rx_crc_errors(self) -> int:
        ...
    @rx_crc_errors.setter
    def rx_crc_errors(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rx_frames(self) -> int:
        ...
    @rx_frames.setter
    def rx_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def uptime_ms(self) -> int:
        """
        [ms]
        """
    @uptime_ms.setter
    def uptime_ms(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class DecoderStats:
    def as_dict(self) -> dict:
        ...
    @property
    def bytes_dropped(self) -> int:
        ...
    @property
    def bytes_in(self) -> int:
        ...
    @property
    def crc_errors(self) -> int:
        ...
    @property
    def frames(self) -> int:
        ...
    @property
    def length_errors(self) -> int:
        ...
    @property
    def payload_errors(self) -> int:
        ...
    @property
    def seq_gaps(self) -> int:
        ...
    @property
    def unknown_types(self) -> int:
        ...
class Frame:
    """
    a CRC-checked frame
    """
    @property
    def message(self) -> typing.Any:
        """
        typed message, None for an unknown type or a wrong payload size
        """
    @property
    def payload(self) -> bytes:
        ...
    @property
    def seq(self) -> int:
        ...
    @property
    def type(self) -> int:
        ...
class FrameDecoder:
    """
    streaming frame decoder with resynchronisation and counters
    """
    def __init__(self) -> None:
        ...
    def feed(self, data: typing_extensions.Buffer) -> list[Frame]:
        """
        feed bytes, return the frames they completed
        """
    def reset(self) -> None:
        ...
    def reset_stream(self) -> None:
        ...
    @property
    def pending(self) -> int:
        ...
    @property
    def stats(self) -> DecoderStats:
        ...
def crc16_ccitt_false(data: typing_extensions.Buffer) -> int:
    """
    CRC-16/CCITT-FALSE (0x1021, init 0xFFFF); b'123456789' -> 0x29B1
    """
@typing.overload
def encode(message: WheelCommand, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: Heartbeat, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: EStop, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: Config, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: WheelState, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: Battery, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
@typing.overload
def encode(message: StatusReport, seq: typing.SupportsInt | typing.SupportsIndex = 0) -> bytes:
    ...
def encode_frame(type: typing.SupportsInt | typing.SupportsIndex, seq: typing.SupportsInt | typing.SupportsIndex, payload: typing_extensions.Buffer) -> bytes:
    """
    any frame (also unknown types, for fault injection); ValueError for a payload over MAX_PAYLOAD (64) bytes
    """
def parse_message(type: typing.SupportsInt | typing.SupportsIndex, payload: typing_extensions.Buffer) -> typing.Any:
    """
    typed message, or None for an unknown type / wrong size
    """
def payload_size(type: typing.SupportsInt | typing.SupportsIndex) -> int | None:
    ...
CRC_SIZE: int = 2
FAULT_COMMAND_CLIPPED: int = 128
FAULT_ESTOP: int = 1
FAULT_LEFT_MOTOR: int = 4
FAULT_OVER_CURRENT: int = 16
FAULT_OVER_TEMPERATURE: int = 64
FAULT_RIGHT_MOTOR: int = 8
FAULT_UNDER_VOLTAGE: int = 32
FAULT_WATCHDOG: int = 2
HEADER_SIZE: int = 5
MAX_PAYLOAD: int = 64
MSG_BATTERY: int = 130
MSG_CONFIG: int = 4
MSG_ESTOP: int = 3
MSG_HEARTBEAT: int = 2
MSG_STATUS: int = 131
MSG_WHEEL_COMMAND: int = 1
MSG_WHEEL_STATE: int = 129
SOF1: int = 170
SOF2: int = 85
