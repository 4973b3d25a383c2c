import json
import re
import subprocess
import sys

from tests.drivers.emulated_dynamixel import EmulatedDynamixelBus
from tests.drivers.emulated_multiflex import EmulatedMultiflex
from waiterbt.cli import main


def test_probe_ir_prints_live_ranges_and_counters(capsys):
    ranges = [0.3, 0.5, 0.02, float("inf"), float("nan"), 0.7, 0.8, 0.9]
    with EmulatedMultiflex(ranges=ranges, rate_hz=100) as device:
        assert main(["probe", "ir", "--port", device.port, "--count", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 4
    assert lines[0].split()[2:] == [
        "0.300",
        "0.500",
        "-inf",
        "inf",
        "nan",
        "0.700",
        "0.800",
        "0.900",
    ]
    # one poll may pick up two frames (it shows the newer): count at least the ones shown
    counters = re.fullmatch(r"frames (\d+), bad crc 0, resyncs 0, bytes dropped 0", lines[-1])
    assert counters and int(counters.group(1)) >= 3


def test_probe_ir_json(capsys):
    with EmulatedMultiflex(ranges=[0.25] * 7 + [float("inf")], rate_hz=100) as device:
        assert main(["probe", "ir", "--port", device.port, "--count", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["device"] == "multiflex" and len(out["frames"]) == 2
    assert out["frames"][0]["ranges"] == [0.25] * 7 + ["inf"]
    assert out["frames"][0]["mm"] == [250] * 7 + [0xFFFF]
    assert out["counters"]["frames"] >= 2 and out["counters"]["bad_crc"] == 0


def test_probe_ir_silent_device_is_exit_3(capsys):
    with EmulatedMultiflex() as device:
        device.silent = True
        assert main(["probe", "ir", "--port", device.port]) == 3
    err = capsys.readouterr().err
    assert (
        err.strip()
        == f"waiterbt probe: error: multiflex on {device.port}: no valid frame within 1 s"
    )


def test_probe_base_reports_each_servo_and_changes_nothing(capsys):
    with EmulatedDynamixelBus() as bus:
        bus.set_hardware_error(2, 0x20)
        assert main(["probe", "base", "--port", bus.port]) == 0
        assert bus.writes == []
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == (
        "servo 1: MX-106(2.0) model 321, firmware 45, 12.0 V, 36 C, hardware error none, "
        "torque off, position mode"
    )
    assert "hardware error overload" in lines[1] and len(lines) == 3


def test_probe_base_json_and_a_missing_servo(capsys):
    with EmulatedDynamixelBus(ids=(1, 2)) as bus:
        assert main(["probe", "base", "--port", bus.port, "--ids", "2", "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert [s["id"] for s in out["servos"]] == [2] and out["servos"][0]["voltage_v"] == 12.0
        assert main(["probe", "base", "--port", bus.port, "--ids", "1,7"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"waiterbt probe: error: dynamixel on {bus.port}: servo 7: ping: There is no status packet"
    ]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "waiterbt", *args], capture_output=True, text=True)


def test_probe_errors_are_one_line_with_exit_codes():
    missing = run_cli("probe", "base", "--port", "/dev/no-such-port-waiterbt")
    assert missing.returncode == 3 and len(missing.stderr.strip().splitlines()) == 1
    assert "dynamixel on /dev/no-such-port-waiterbt: cannot open port" in missing.stderr
    bad_ids = run_cli("probe", "base", "--ids", "1,x")
    assert bad_ids.returncode == 2 and "--ids must be" in bad_ids.stderr
    bad_count = run_cli("probe", "ir", "--count", "0")
    assert bad_count.returncode == 2 and "--count must be a positive integer" in bad_count.stderr
    assert "Traceback" not in missing.stderr + bad_ids.stderr + bad_count.stderr
