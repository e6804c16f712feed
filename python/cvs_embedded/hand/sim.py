"""Start ``cvs-firmware-sim`` (the hand firmware simulator) as a separate process.

::

    from cvs_embedded.hand import Hand, Simulator
    with Simulator(speed=1.0, seed=1) as sim:        # a pseudo-terminal; sim.url = "/dev/pts/N"
        with Hand(sim.url) as hand:
            hand.preshape("PM")

The binary is found, in order: ``$CVS_FIRMWARE_SIM``; the imported package's ``bin/`` (where
``pip install`` puts it); the newest CMake build of the source checkout the package was imported
from (``build*/firmware_sim/``, ``build*/*/firmware_sim/``); ``cvs-firmware-sim`` on ``PATH``.
"""
from __future__ import annotations

import os
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Mapping, Sequence

BINARY = "cvs-firmware-sim"


def _candidates() -> list[Path]:
    env = os.environ.get("CVS_FIRMWARE_SIM")
    if env:
        return [Path(env)]
    import cvs_embedded

    # 1. next to the imported package (a wheel or an editable install puts it in bin/)
    out = [Path(base) / "bin" / BINARY for base in getattr(cvs_embedded, "__path__", [])]
    # 2. the newest CMake build of the source checkout the package was imported from
    root = Path(__file__).resolve().parents[3]  # python/cvs_embedded/hand/sim.py -> checkout
    if (root / "firmware_sim" / "CMakeLists.txt").is_file():
        builds = list(root.glob(f"build*/firmware_sim/{BINARY}")) + list(root.glob(f"build*/*/firmware_sim/{BINARY}"))
        out += sorted(builds, key=lambda p: p.stat().st_mtime, reverse=True)
    # 3. PATH
    on_path = shutil.which(BINARY)
    if on_path:
        out.append(Path(on_path))
    return out


def find_simulator() -> Path:
    """Path of the simulator binary; FileNotFoundError says where it looked."""
    tried = _candidates()
    for p in tried:
        if p.is_file() and os.access(p, os.X_OK):
            return p
    if os.environ.get("CVS_FIRMWARE_SIM"):
        raise FileNotFoundError(f"CVS_FIRMWARE_SIM={os.environ['CVS_FIRMWARE_SIM']!r} is not an executable file")
    raise FileNotFoundError(
        f"{BINARY} not found (looked in: {', '.join(str(p) for p in tried) or 'nothing'}); install the package with "
        f"pip, build it with CMake (target {BINARY}), or set CVS_FIRMWARE_SIM to its path")


class Simulator:
    """A running ``cvs-firmware-sim`` process; ``url`` is what :class:`Hand` opens."""

    def __init__(self, transport: str = "pty", *, speed: float = 1.0, seed: int = 1, baud: int = 115200,
                 tcp_port: int = 0, watchdog_ms: int = 0, obj: str | None = None,
                 params: Mapping[str, float] | None = None, extra_args: Sequence[str] = (), binary: str | os.PathLike | None = None,
                 start_timeout_s: float = 10.0):
        if transport not in ("pty", "tcp"):
            raise ValueError(f"transport must be 'pty' or 'tcp' (stdio is for the CLI), got {transport!r}")
        self.binary = Path(binary) if binary is not None else find_simulator()
        args = [str(self.binary), f"--{transport}"]
        if transport == "tcp":
            args.append(str(int(tcp_port)))
        args += ["--speed", repr(float(speed)), "--seed", str(int(seed)), "--baud", str(int(baud)),
                 "--watchdog-ms", str(int(watchdog_ms))]
        if obj is not None:
            args += ["--object", obj]
        for name, value in (params or {}).items():  # hand model / LLMC gains: cvs-firmware-sim --list-params
            args += ["--param", f"{name}={float(value)!r}"]
        if sys.platform.startswith("linux"):
            args.append("--die-with-parent")
        args += list(extra_args)
        self.args = args
        self.speed = float(speed)
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE)
        try:
            line = self._first_line(start_timeout_s)
        except BaseException:
            self.stop()
            raise
        kind, _, where = line.partition(" ")
        if kind == "PTY":
            self.url = where
        elif kind == "TCP":
            self.url = f"socket://{where}"
        else:
            self.stop()
            raise RuntimeError(f"{self.binary} announced {line!r}, expected 'PTY <path>' or 'TCP <host:port>'")

    def _first_line(self, timeout_s: float) -> str:
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        buf = b""
        deadline = time.monotonic() + timeout_s
        while b"\n" not in buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"{self.binary} did not announce its port within {timeout_s:g} s")
            ready, _, _ = select.select([fd], [], [], left)
            if ready:
                chunk = os.read(fd, 256)
                if not chunk:
                    err = self.proc.stderr.read().decode(errors="replace").strip() if self.proc.stderr else ""
                    raise RuntimeError(f"{self.binary} exited ({self.proc.wait()}) before announcing its port: {err}")
                buf += chunk
        return buf.split(b"\n", 1)[0].decode().strip()

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout_s: float = 3.0) -> int:
        """Terminate the process (SIGTERM, then SIGKILL); returns its exit code."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for s in (self.proc.stdout, self.proc.stderr):
            if s is not None:
                s.close()
        return self.proc.returncode

    def __enter__(self) -> "Simulator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
