"""Private parameters of the two driver nodes: names, documented defaults, validation (no ROS)."""
import pytest

from orchard_plugins.ros import rplidar_node, stm32_base_node


class FakeRospy:
    def __init__(self, values=None):
        self.values = values or {}
        self.asked = []

    def get_param(self, name, default):
        self.asked.append(name)
        return self.values.get(name, default)


def test_rplidar_defaults_match_the_docs():
    fake = FakeRospy()
    p = rplidar_node.read_params(fake)
    b = rplidar_node.read_scan_params(fake)
    assert (p.serial_port, p.serial_baudrate) == ("/dev/ttyUSB0", 115200)
    assert (b.range_min, b.range_max, b.angle_compensate, b.inverted) == (0.15, 12.0, True, False)
    assert {"~serial_port", "~serial_baudrate", "~inverted", "~angle_compensate", "~scan_mode"} <= set(fake.asked)
    assert p.scan_mode == "auto"


@pytest.mark.parametrize("value,mode", [("", "auto"), ("Express", "express"), ("Standard", "standard"),
                                        ("auto", "auto")])
def test_rplidar_scan_mode_spellings(value, mode):
    assert rplidar_node.read_params(FakeRospy({"~scan_mode": value})).scan_mode == mode


def test_rplidar_unknown_scan_mode_is_refused():
    with pytest.raises(ValueError, match="scan_mode"):
        rplidar_node.read_params(FakeRospy({"~scan_mode": "Boost"}))


def test_rplidar_overrides_and_validation():
    b = rplidar_node.read_scan_params(FakeRospy({"~inverted": True, "~range_max": 8.0}))
    assert b.inverted and b.range_max == 8.0
    with pytest.raises(ValueError):
        rplidar_node.read_scan_params(FakeRospy({"~range_max": 0.1}))
    with pytest.raises(ValueError):
        rplidar_node.read_params(FakeRospy({"~scan_timeout": 0.0}))


def test_base_defaults_match_the_docs():
    fake = FakeRospy()
    p = stm32_base_node.read_params(fake)
    assert (p.port, p.baud, p.track_width, p.cmd_timeout, p.rate) == ("/dev/ttyACM0", 115200, 0.42, 0.5, 20.0)
    assert p.max_wheel_speed == 1.0 and p.ticks_per_meter == 2000.0 and p.chassis_watchdog_ms == 300
    for name in ("~port", "~baud", "~track_width", "~max_wheel_speed", "~cmd_timeout", "~rate"):
        assert name in fake.asked


def test_base_overrides_and_validation():
    p = stm32_base_node.read_params(FakeRospy({"~track_width": 0.5, "~baud": "57600"}))
    assert p.track_width == 0.5 and p.baud == 57600
    with pytest.raises(ValueError):
        stm32_base_node.read_params(FakeRospy({"~track_width": -1}))
    with pytest.raises(ValueError):
        stm32_base_node._diag6([1, 2, 3])
    cov = stm32_base_node._diag6([1, 2, 3, 4, 5, 6])
    assert cov[0] == 1 and cov[7] == 2 and cov[35] == 6 and sum(cov) == 21
    assert stm32_base_node.fault_text(0) == "none"
    assert "e-stop" in stm32_base_node.fault_text(1)
