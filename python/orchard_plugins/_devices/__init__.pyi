"""
Device codecs of orchard_plugins: RPLIDAR A1, STM32 chassis, differential drive
"""
from __future__ import annotations
import typing
from . import rplidar
from . import base
__all__: list[str] = ['WheelCommandStatus', 'WheelSpeeds', 'base', 'integrate_arc', 'integrate_wheel_travel', 'rplidar', 'twist_from_wheel_speeds', 'wheel_speeds_from_twist']
class WheelCommandStatus:
    """
    Members:
    
      OK
    
      SATURATED
    
      INVALID_INPUT
    """
    INVALID_INPUT: typing.ClassVar[WheelCommandStatus]
    OK: typing.ClassVar[WheelCommandStatus]
    SATURATED: typing.ClassVar[WheelCommandStatus]
    __members__: typing.ClassVar[dict[str, WheelCommandStatus]]
    @typing.overload
    def __eq__(self, other: WheelCommandStatus) -> bool:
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
    def __ne__(self, other: WheelCommandStatus) -> bool:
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
class WheelSpeeds:
    @property
    def left(self) -> float:
        """
        [m/s]
        """
    @property
    def reason(self) -> str:
        ...
    @property
    def right(self) -> float:
        """
        [m/s]
        """
    @property
    def scale(self) -> float:
        ...
    @property
    def status(self) -> WheelCommandStatus:
        ...
def integrate_arc(x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.SupportsFloat | typing.SupportsIndex, v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float, float]:
    """
    exact arc of a constant twist over dt -> (x, y, yaw)
    """
def integrate_wheel_travel(x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.SupportsFloat | typing.SupportsIndex, d_left: typing.SupportsFloat | typing.SupportsIndex, d_right: typing.SupportsFloat | typing.SupportsIndex, track_width: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float, float]:
    """
    odometry step from wheel travel [m] -> (x, y, yaw)
    """
def twist_from_wheel_speeds(left: typing.SupportsFloat | typing.SupportsIndex, right: typing.SupportsFloat | typing.SupportsIndex, track_width: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float]:
    """
    eq. 1: (v, w) from wheel speeds
    """
def wheel_speeds_from_twist(v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, track_width: typing.SupportsFloat | typing.SupportsIndex, max_wheel_speed: typing.SupportsFloat | typing.SupportsIndex) -> WheelSpeeds:
    """
    Inverse of eq. 1 (v_l = v - w B/2, v_r = v + w B/2), both wheels scaled to keep the curvature when one exceeds max_wheel_speed; ValueError on a bad track_width / max_wheel_speed
    """
