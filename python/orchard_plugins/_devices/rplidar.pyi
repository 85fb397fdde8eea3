"""
RPLIDAR A1 serial protocol codec
"""
from __future__ import annotations
import numpy
import numpy.dtypes
import numpy.typing
import typing
import typing_extensions
__all__: list[str] = ['CAPSULE_SIZE', 'CMD_EXPRESS_SCAN', 'CMD_FORCE_SCAN', 'CMD_GET_HEALTH', 'CMD_GET_INFO', 'CMD_GET_SAMPLERATE', 'CMD_RESET', 'CMD_SCAN', 'CMD_STOP', 'DESCRIPTOR_SIZE', 'DecodeOutput', 'Decoder', 'DecoderStats', 'Descriptor', 'DeviceHealth', 'DeviceInfo', 'EXPRESS_MIN_FIRMWARE', 'EXPRESS_QUALITY', 'ExpressCapsule', 'HealthStatus', 'LaserScanData', 'RESP_EXPRESS_SCAN', 'RESP_HEALTH', 'RESP_INFO', 'RESP_SAMPLERATE', 'RESP_SCAN', 'Request', 'RequestDecoder', 'RequestDecoderStats', 'Response', 'SAMPLES_PER_CAPSULE', 'SAMPLE_DTYPE', 'SAMPLE_SIZE', 'SampleRate', 'ScanBuildParams', 'ScanStatus', 'SendMode', 'angle_diff_q6', 'build_scan', 'capsule_looks_valid', 'decode_capsule', 'encode_capsules', 'encode_descriptor', 'encode_health', 'encode_info', 'encode_request', 'encode_sample_rate', 'encode_samples', 'express_scan_payload', 'known_descriptor', 'parse_health', 'parse_info', 'parse_sample_rate']
class SendMode:
    """
    Members:
    
      SINGLE
    
      MULTIPLE
    """
    MULTIPLE: typing.ClassVar[SendMode]
    SINGLE: typing.ClassVar[SendMode]
    __members__: typing.ClassVar[dict[str, SendMode]]
    @typing.overload
    def __eq__(self, other: SendMode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SendMode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class HealthStatus:
    """
    Members:
    
      GOOD
    
      WARNING
    
      ERROR
    """
    ERROR: typing.ClassVar[HealthStatus]
    GOOD: typing.ClassVar[HealthStatus]
    WARNING: typing.ClassVar[HealthStatus]
    __members__: typing.ClassVar[dict[str, HealthStatus]]
    @typing.overload
    def __eq__(self, other: HealthStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: HealthStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ScanStatus:
    """
    Members:
    
      OK
    
      TOO_FEW_SAMPLES
    
      BAD_ANGLES
    """
    BAD_ANGLES: typing.ClassVar[ScanStatus]
    OK: typing.ClassVar[ScanStatus]
    TOO_FEW_SAMPLES: typing.ClassVar[ScanStatus]
    __members__: typing.ClassVar[dict[str, ScanStatus]]
    @typing.overload
    def __eq__(self, other: ScanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ScanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Descriptor:
    """
    A response descriptor
    """
    __hash__: typing.ClassVar[None] = None
    mode: SendMode
    def __eq__(self, arg0: Descriptor) -> bool:
        ...
    def __init__(self, length: typing.SupportsInt | typing.SupportsIndex, mode: SendMode, type: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def length(self) -> int:
        """
        [bytes] response length
        """
    @length.setter
    def length(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def type(self) -> int:
        ...
    @type.setter
    def type(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class DeviceInfo:
    """
    GET_INFO payload
    """
    serial: bytes
    def __init__(self) -> None:
        ...
    @property
    def firmware_major(self) -> int:
        ...
    @firmware_major.setter
    def firmware_major(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def firmware_minor(self) -> int:
        ...
    @firmware_minor.setter
    def firmware_minor(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def hardware(self) -> int:
        ...
    @hardware.setter
    def hardware(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def model(self) -> int:
        ...
    @model.setter
    def model(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def serial_hex(self) -> str:
        ...
    @property
    def supports_express_scan(self) -> bool:
        """
        firmware >= 1.17: legacy EXPRESS_SCAN (the SDK's GET_INFO check)
        """
class ExpressCapsule:
    """
    one legacy express capsule (84 bytes, 32 samples)
    """
    def __init__(self) -> None:
        ...
    @property
    def distance_mm(self) -> numpy.typing.NDArray[numpy.uint16]:
        """
        [mm] 32 distances in time order (a copy)
        """
    @property
    def dtheta_q3(self) -> numpy.typing.NDArray[numpy.int8]:
        """
        [deg/8] 32 signed angle compensations (a copy)
        """
    @property
    def start(self) -> bool:
        """
        S: first capsule of a new express scan
        """
    @start.setter
    def start(self, arg0: bool) -> None:
        ...
    @property
    def start_angle_q6(self) -> int:
        """
        [deg/64] omega
        """
    @start_angle_q6.setter
    def start_angle_q6(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class DeviceHealth:
    """
    GET_HEALTH payload
    """
    status: HealthStatus
    def __init__(self, status: HealthStatus = ..., error_code: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def error_code(self) -> int:
        ...
    @error_code.setter
    def error_code(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SampleRate:
    """
    GET_SAMPLERATE payload
    """
    def __init__(self, standard_us: typing.SupportsInt | typing.SupportsIndex = 0, express_us: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def express_us(self) -> int:
        """
        [us] per sample in EXPRESS_SCAN
        """
    @express_us.setter
    def express_us(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def standard_us(self) -> int:
        """
        [us] per sample in SCAN
        """
    @standard_us.setter
    def standard_us(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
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
    def capsule_failures(self) -> int:
        """
        in-sync capsules that failed
        """
    @property
    def capsules(self) -> int:
        """
        express capsules that passed their checks
        """
    @property
    def capsules_dropped(self) -> int:
        """
        checked capsules whose samples could not be placed
        """
    @property
    def capsules_estimated(self) -> int:
        """
        capsules expanded with the last span (successor lost)
        """
    @property
    def check_failures(self) -> int:
        ...
    @property
    def descriptors(self) -> int:
        ...
    @property
    def express_samples(self) -> int:
        """
        samples from capsules
        """
    @property
    def responses(self) -> int:
        ...
    @property
    def samples(self) -> int:
        ...
    @property
    def unknown_descriptors(self) -> int:
        ...
class Response:
    """
    A single response after its descriptor
    """
    @property
    def payload(self) -> bytes:
        ...
    @property
    def type(self) -> int:
        ...
class DecodeOutput:
    @property
    def descriptors(self) -> list[Descriptor]:
        ...
    @property
    def responses(self) -> list[Response]:
        ...
    @property
    def samples(self) -> numpy.ndarray:
        """
        structured array of SAMPLE_DTYPE
        """
class Decoder:
    """
    Streaming decoder of the device byte stream (descriptors, single responses, 5-byte samples and 84-byte express capsules, with resynchronisation)
    """
    def __init__(self) -> None:
        ...
    def assume_scan_stream(self) -> None:
        ...
    def feed(self, data: typing_extensions.Buffer) -> DecodeOutput:
        ...
    def reset(self) -> None:
        ...
    def reset_stream(self) -> None:
        """
        forget buffered bytes and state, keep counters
        """
    @property
    def in_express_stream(self) -> bool:
        ...
    @property
    def in_scan_stream(self) -> bool:
        ...
    @property
    def pending(self) -> int:
        ...
    @property
    def stats(self) -> DecoderStats:
        ...
class Request:
    @property
    def command(self) -> int:
        ...
    @property
    def payload(self) -> bytes:
        ...
class RequestDecoderStats:
    @property
    def bytes_dropped(self) -> int:
        ...
    @property
    def checksum_errors(self) -> int:
        ...
    @property
    def requests(self) -> int:
        ...
class RequestDecoder:
    """
    Device side: decodes host requests
    """
    def __init__(self) -> None:
        ...
    def feed(self, data: typing_extensions.Buffer) -> list[Request]:
        ...
    @property
    def stats(self) -> RequestDecoderStats:
        ...
class ScanBuildParams:
    """
    LaserScan assembly (rplidar_ros conventions)
    """
    angle_compensate: bool
    inverted: bool
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        ...
    @property
    def angle_compensate_multiple(self) -> int:
        ...
    @angle_compensate_multiple.setter
    def angle_compensate_multiple(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def range_max(self) -> float:
        """
        [m]
        """
    @range_max.setter
    def range_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_min(self) -> float:
        """
        [m]
        """
    @range_min.setter
    def range_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LaserScanData:
    @property
    def angle_increment(self) -> float:
        """
        [rad]
        """
    @property
    def angle_max(self) -> float:
        """
        [rad]
        """
    @property
    def angle_min(self) -> float:
        """
        [rad]
        """
    @property
    def intensities(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    @property
    def ranges(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    @property
    def reason(self) -> str:
        ...
    @property
    def samples_in(self) -> int:
        ...
    @property
    def samples_valid(self) -> int:
        ...
    @property
    def status(self) -> ScanStatus:
        ...
def angle_diff_q6(a_q6: typing.SupportsInt | typing.SupportsIndex, b_q6: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    AngleDiff of the express protocol [deg/64]: b - a, or 360 deg + b - a when a > b
    """
def build_scan(samples: numpy.ndarray, params: ScanBuildParams = ...) -> LaserScanData:
    """
    One revolution of samples -> LaserScan body (ROS angle = pi - device angle)
    """
def capsule_looks_valid(capsule: typing_extensions.Buffer) -> bool:
    """
    84 bytes with sync nibbles 0xA / 0x5, a matching XOR checksum and angle < 360 deg
    """
def decode_capsule(capsule: typing_extensions.Buffer) -> ExpressCapsule:
    """
    decode 84 bytes without checking them (see capsule_looks_valid)
    """
def encode_capsules(start_angle_q6: numpy.ndarray, start: numpy.ndarray, distance_mm: numpy.ndarray, dtheta_q3: numpy.ndarray) -> bytes:
    """
    Encode n capsules: start_angle_q6 (n,), start (n,), distance_mm (n, 32) [mm, clipped to 14 bits], dtheta_q3 (n, 32) [deg/8, clipped to -32..31]
    """
def encode_descriptor(descriptor: Descriptor) -> bytes:
    ...
def encode_health(health: DeviceHealth) -> bytes:
    ...
def encode_info(info: DeviceInfo) -> bytes:
    ...
def encode_request(command: typing.SupportsInt | typing.SupportsIndex, payload: typing_extensions.Buffer = b'') -> bytes:
    """
    0xA5 cmd [size payload checksum]
    """
def encode_sample_rate(rate: SampleRate) -> bytes:
    ...
def encode_samples(angle_q6: numpy.ndarray, distance_q2: numpy.ndarray, quality: numpy.ndarray, start: numpy.ndarray) -> bytes:
    """
    Encode 5-byte scan samples from four equal-length integer arrays
    """
def express_scan_payload() -> bytes:
    """
    the 5-byte payload of a legacy EXPRESS_SCAN request (working mode 0)
    """
def known_descriptor(type: typing.SupportsInt | typing.SupportsIndex) -> Descriptor | None:
    """
    The descriptor the device sends for a data type, None when unknown
    """
def parse_health(payload: typing_extensions.Buffer) -> DeviceHealth | None:
    """
    GET_HEALTH payload (3 bytes) or None
    """
def parse_info(payload: typing_extensions.Buffer) -> DeviceInfo | None:
    """
    GET_INFO payload (20 bytes) or None
    """
def parse_sample_rate(payload: typing_extensions.Buffer) -> SampleRate | None:
    """
    GET_SAMPLERATE payload (4 bytes) or None
    """
CAPSULE_SIZE: int = 84
CMD_EXPRESS_SCAN: int = 130
CMD_FORCE_SCAN: int = 33
CMD_GET_HEALTH: int = 82
CMD_GET_INFO: int = 80
CMD_GET_SAMPLERATE: int = 89
CMD_RESET: int = 64
CMD_SCAN: int = 32
CMD_STOP: int = 37
DESCRIPTOR_SIZE: int = 7
EXPRESS_MIN_FIRMWARE: tuple = (1, 17)
EXPRESS_QUALITY: int = 47
RESP_EXPRESS_SCAN: int = 130
RESP_HEALTH: int = 6
RESP_INFO: int = 4
RESP_SAMPLERATE: int = 21
RESP_SCAN: int = 129
SAMPLE_DTYPE: numpy.dtypes.VoidDType
SAMPLE_SIZE: int = 5
SAMPLES_PER_CAPSULE: int = 32
