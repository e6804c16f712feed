"""Exceptions of the hand link.

::

    HandError
    ├── HandLinkError            the port: cannot open, I/O failed, closed
    │   └── HandTimeoutError     no reply in time (after the retries allowed for the command)
    ├── HandProtocolError        bytes that are not a valid frame / reply of this protocol
    │   └── FrameError           one received frame failed to decode
    │       ├── CobsError, FrameTooShortError, FrameTooLongError, CrcError,
    │       └── VersionError, LengthError
    └── HandCommandError         the hand answered with an error status (``.status``)
        ├── HandRangeError       OUT_OF_RANGE
        └── HandFaultError       FAULT_LATCHED: clear the fault first (``.fault``)
"""
from __future__ import annotations

from typing import Any


class HandError(Exception):
    """Base class of every error raised by :mod:`cvs_embedded.hand`."""


class HandLinkError(HandError):
    """The serial link failed: the port cannot be opened, read or written, or is closed."""


class HandTimeoutError(HandLinkError):
    """No valid reply arrived in time."""


class HandProtocolError(HandError):
    """Received bytes that do not form a valid frame or reply of this protocol."""


class FrameError(HandProtocolError):
    """One frame (the bytes between two delimiters) failed to decode.

    ``kind`` names the failure as the shared test vectors and the firmware parser do.
    """

    kind = "frame_error"


class CobsError(FrameError):
    kind = "cobs_error"


class FrameTooShortError(FrameError):
    kind = "too_short"


class FrameTooLongError(FrameError):
    kind = "oversized"


class CrcError(FrameError):
    kind = "bad_crc"

    def __init__(self, message: str, *, seq: int, cmd: int):
        super().__init__(message)
        self.seq = seq
        self.cmd = cmd


class VersionError(FrameError):
    kind = "bad_version"


class LengthError(FrameError):
    kind = "bad_length"


class HandCommandError(HandError):
    """The hand rejected a command; ``status`` is the :class:`~cvs_embedded.hand.protocol.Status`."""

    def __init__(self, message: str, *, status: Any, command: Any):
        super().__init__(message)
        self.status = status
        self.command = command


class HandRangeError(HandCommandError):
    """A value outside its documented range (OUT_OF_RANGE)."""


class HandFaultError(HandCommandError):
    """A fault is latched; motion commands are refused until :meth:`Hand.clear_fault`."""

    def __init__(self, message: str, *, status: Any, command: Any, fault: Any = None):
        super().__init__(message, status=status, command=command)
        self.fault = fault
