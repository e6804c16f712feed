"""The hand: protocol codec, :class:`Hand` client (pyserial) and the firmware simulator launcher.

See ``docs/protocol.md`` for the wire protocol and ``firmware_sim/`` for the firmware end.
"""
from __future__ import annotations

from .client import Hand, LinkStats
from .config import GRASP_NAMES, GraspEntry, GraspTable, HandLink
from .errors import (
    CobsError,
    CrcError,
    FrameError,
    FrameTooLongError,
    FrameTooShortError,
    HandCommandError,
    HandError,
    HandFaultError,
    HandLinkError,
    HandProtocolError,
    HandRangeError,
    HandTimeoutError,
    LengthError,
    VersionError,
)
from .protocol import Command, Fault, HandStatus, Mode, ObjectFlag, Status, StatusFlag, Telemetry, VersionInfo
from .sim import Simulator, find_simulator

__all__ = [
    "Hand", "LinkStats", "Simulator", "find_simulator",
    "GRASP_NAMES", "GraspEntry", "GraspTable", "HandLink",
    "Command", "Status", "Fault", "Mode", "StatusFlag", "ObjectFlag", "HandStatus", "Telemetry", "VersionInfo",
    "HandError", "HandLinkError", "HandTimeoutError", "HandProtocolError", "HandCommandError", "HandRangeError",
    "HandFaultError", "FrameError", "CobsError", "CrcError", "FrameTooShortError", "FrameTooLongError",
    "VersionError", "LengthError",
]
