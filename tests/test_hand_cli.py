"""``cvs-embedded hand`` and ``cvs-embedded hand-sim`` end to end (simulator process, pty)."""
from __future__ import annotations

import json

import pytest

from cvs_embedded.cli import main
from cvs_embedded.hand import Hand, Mode, Simulator


@pytest.fixture
def sim():
    with Simulator(speed=2.0) as s:
        yield s


def test_status_prints_the_hand_state(sim, capsys):
    assert main(["hand", "--port", sim.url, "status"]) == 0
    out = capsys.readouterr().out
    assert "fault      NONE" in out and "modes      HOLD HOLD HOLD HOLD HOLD HOLD" in out
    assert "WATCHDOG" in out  # the driver enabled the watchdog from [hand_link]


def test_preshape_json_reports_targets_and_positions(sim, capsys):
    assert main(["hand", "--port", sim.url, "--json", "--wait", "preshape", "LM"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["action"] == "preshape" and len(out["positions_pct"]) == 6
    assert all(abs(p - t) <= 2.0 for p, t in zip(out["positions_pct"], out["targets_pct"]))
    with Hand(sim.url, configure=False) as h:
        assert h.status().modes == (Mode.HOLD,) * 6  # the CLI left the hand stopped


def test_close_stream_and_version(sim, capsys):
    assert main(["hand", "--port", sim.url, "close", "B"]) == 0
    assert "forces" in capsys.readouterr().out
    assert main(["hand", "--port", sim.url, "--json", "stream", "--rate", "100", "--count", "4"]) == 0
    frames = json.loads(capsys.readouterr().out)["frames"]
    assert len(frames) == 4 and all(len(f["positions_pct"]) == 6 for f in frames)
    assert main(["hand", "--port", sim.url, "version"]) == 0
    assert "CVS-SIM firmware 0.1.0, protocol 1, 6 motors" in capsys.readouterr().out


@pytest.mark.parametrize("argv, msg", [
    (["hand", "--port", "/dev/does-not-exist", "status"], "cannot open hand port"),
    (["hand", "--sim", "preshape"], "needs a grasp"),
    (["hand", "--sim", "preshape", "QQ"], "unknown grasp 'QQ'"),
    (["hand", "--sim", "stop", "PM"], "takes no grasp"),
])
def test_user_errors_are_one_line_and_exit_2(argv, msg, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "\n" not in err


def test_hand_sim_serves_tcp_for_a_bounded_time(capfd):
    assert main(["hand-sim", "--tcp", "0", "--duration", "0.2", "--speed", "1"]) == 0
    assert capfd.readouterr().out.startswith("TCP 127.0.0.1:")


def test_hand_sim_rejects_bad_speed(capsys):
    assert main(["hand-sim", "--speed", "0"]) == 2
    assert "--speed" in capsys.readouterr().err
