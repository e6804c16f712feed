"""The driver's retries through a lossy link: a TCP proxy between Hand and the simulator drops a
reply or corrupts a request, and the command must still be applied exactly once."""
from __future__ import annotations

import socket
import threading

import pytest

from cvs_embedded.hand import Command, Hand, HandTimeoutError, Simulator
from cvs_embedded.hand import protocol as P


class LossyProxy:
    """socket://127.0.0.1:port that forwards to the simulator, frame by frame, with faults:
    ``drop_reply_to``: commands whose first reply is dropped; ``corrupt_request``: commands
    whose first request has a payload bit flipped (the hand answers it with a NAK)."""

    def __init__(self, target_url: str, drop_reply_to=(), corrupt_request=(), drop_all_replies_to=()):
        host, port = target_url.removeprefix("socket://").split(":")
        self.upstream = socket.create_connection((host, int(port)))
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(1)
        self.url = f"socket://127.0.0.1:{self.listener.getsockname()[1]}"
        self.drop_reply_to = set(int(c) for c in drop_reply_to)
        self.drop_all = set(int(c) for c in drop_all_replies_to)
        self.corrupt_request = set(int(c) for c in corrupt_request)
        self.dropped: list[int] = []
        self.corrupted: list[int] = []
        self._stop = False
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        self.client, _ = self.listener.accept()
        threading.Thread(target=self._pump, args=(self.client, self.upstream, self._to_hand), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.upstream, self.client, self._to_host), daemon=True).start()

    @staticmethod
    def _pump(src, dst, fn):
        buf = b""
        while True:
            try:
                data = src.recv(4096)
            except OSError:
                return
            if not data:
                return
            buf += data
            while b"\x00" in buf:
                frame, buf = buf.split(b"\x00", 1)
                out = fn(frame)
                if out is not None:
                    try:
                        dst.sendall(out + b"\x00")
                    except OSError:
                        return

    def _to_hand(self, enc: bytes):
        try:
            f = P.decode_frame(enc)
        except P.FrameError:
            return enc
        if f.cmd in self.corrupt_request:
            self.corrupt_request.discard(f.cmd)
            self.corrupted.append(f.cmd)
            body = bytearray(P.cobs_decode(enc))
            body[-3] ^= 0x01  # last payload (or header) byte: the CRC no longer matches
            return P.cobs_encode(bytes(body))
        return enc

    def _to_host(self, enc: bytes):
        try:
            f = P.decode_frame(enc)
        except P.FrameError:
            return enc
        cmd = f.cmd & 0x7F
        if f.cmd != P.TELEMETRY and f.cmd != P.NAK and (cmd in self.drop_reply_to or cmd in self.drop_all):
            self.drop_reply_to.discard(cmd)
            self.dropped.append(cmd)
            return None
        return enc

    def close(self):
        for s in (self.upstream, self.listener, getattr(self, "client", None)):
            if s is not None:
                s.close()


@pytest.fixture
def tcp_sim():
    with Simulator("tcp", speed=1.0) as s:
        yield s


def test_a_lost_reply_is_retried_with_the_same_seq_and_applied_once(tcp_sim):
    proxy = LossyProxy(tcp_sim.url, drop_reply_to=[Command.SET_BOTH])
    try:
        with Hand(proxy.url, keepalive=False, watchdog_ms=0, timeout_s=0.1, retries=3) as h:
            before = h.status()
            h.preshape("PM")  # its first reply is lost; the driver re-sends the same frame
            after = h.status()
            assert proxy.dropped == [Command.SET_BOTH]
            assert h.stats.retries == 1
            assert after.applied - before.applied == 1  # applied once
            assert after.duplicates - before.duplicates == 1  # the retry was answered from the cache
    finally:
        proxy.close()


def test_a_corrupted_request_is_nakked_and_resent(tcp_sim):
    proxy = LossyProxy(tcp_sim.url, corrupt_request=[Command.SET_POSITIONS])
    try:
        with Hand(proxy.url, keepalive=False, watchdog_ms=0) as h:
            before = h.status()
            h.set_positions([40] * 6)
            after = h.status()
            assert proxy.corrupted == [Command.SET_POSITIONS]
            assert h.stats.naks == 1 and h.stats.retries == 0
            assert after.applied - before.applied == 1
            assert after.rx_errors - before.rx_errors == 1
    finally:
        proxy.close()


def test_a_non_idempotent_command_is_not_retried_when_its_reply_is_lost(tcp_sim):
    proxy = LossyProxy(tcp_sim.url, drop_reply_to=[Command.CLEAR_FAULT])
    try:
        with Hand(proxy.url, keepalive=False, watchdog_ms=0, timeout_s=0.1) as h:
            before = h.status()
            with pytest.raises(HandTimeoutError, match="not idempotent"):
                h.clear_fault()
            after = h.status()
            assert h.stats.retries == 0
            assert after.applied - before.applied == 1  # it was applied; the host was told it may have been
    finally:
        proxy.close()


def test_a_link_that_loses_every_reply_ends_in_a_timeout_after_the_retries(tcp_sim):
    proxy = LossyProxy(tcp_sim.url, drop_all_replies_to=[Command.READ_FORCES])
    try:
        with Hand(proxy.url, keepalive=False, watchdog_ms=0, timeout_s=0.05, retries=2) as h:
            with pytest.raises(HandTimeoutError, match="2 retries"):
                h.read_forces()
            assert proxy.dropped == [Command.READ_FORCES] * 3
            assert len(h.read_positions()) == 6  # the link itself still works
    finally:
        proxy.close()
