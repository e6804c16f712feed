"""``cvs-embedded run``: the controller on real hardware (or a recorded session).

    cvs-embedded run --camera 0 --daq Dev1 --hand /dev/ttyUSB0            # bench
    cvs-embedded run --camera 0 --daq Dev1 --hand /dev/ttyUSB0 --check    # open each device, report
    cvs-embedded run ... --record session1/                               # and record everything
    cvs-embedded run --replay session1/ [--hand URL]                      # offline replay
"""
from __future__ import annotations

import argparse
import sys

from . import CliError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run the controller on the bench: camera, NI DAQ (EMG, SRF04) and the hand",
                       description="Shared control on real devices: EMG and ultrasound through an NI DAQ "
                                   "(nidaqmx), the camera through OpenCV, the hand over a serial port.")
    p.add_argument("--camera", help="camera: device index, video file or stream URL")
    p.add_argument("--width", type=int, help="camera frame width to request")
    p.add_argument("--height", type=int, help="camera frame height to request")
    p.add_argument("--fps", type=float, help="camera frame rate to request")
    p.add_argument("--daq", metavar="DEV", help="NI DAQ device name, e.g. Dev1")
    p.add_argument("--emg-channels", default="ai0,ai1", help="flexor,extensor analogue inputs (default ai0,ai1)")
    p.add_argument("--terminal", default="DIFF", choices=("DIFF", "RSE", "NRSE", "PSEUDO_DIFF", "DEFAULT"),
                   help="analogue input terminal configuration (default DIFF)")
    p.add_argument("--ultrasound", default="ctr0,ctr1", help="trigger,echo counters of the SRF04 (default ctr0,ctr1)")
    p.add_argument("--hand", help="hand port: /dev/ttyUSB0, a pty, socket://host:port; 'none' logs commands only")
    p.add_argument("--replay", metavar="DIR", help="replay a recorded session instead of live devices")
    p.add_argument("--record", metavar="DIR", help="record the session (EMG, frames, distances, events) to DIR")
    p.add_argument("--mode", choices=("rolling", "paper"), help="estimation mode (default from [control] mode)")
    p.add_argument("--duration", type=float, help="stop after this many seconds (default: until Ctrl-C)")
    p.add_argument("--config", help="TOML file (e.g. written by `cvs-embedded calibrate`)")
    p.add_argument("--check", action="store_true", help="open each device, report what works, and exit")
    p.set_defaults(func=run)


class LogHand:
    """``--hand none``: no hand attached; every command is printed instead of sent."""

    last_sent_at = None

    def __init__(self, out=None):
        self.out = out

    def _say(self, what: str) -> None:
        print(f"  hand (not connected): {what}", file=self.out or sys.stdout)

    def neutral(self) -> None:
        self._say("neutral")

    def preshape(self, grasp) -> None:
        self._say(f"preshape {grasp}")

    def close(self, grasp) -> None:
        self._say(f"close {grasp}")

    def open(self) -> None:
        self._say("open")

    def disconnect(self) -> None:
        pass


def _pair(text: str, what: str) -> tuple[str, str]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts):
        raise CliError(f"{what}: expected two names separated by a comma, got {text!r}")
    return parts[0], parts[1]


def _check(args, cfg) -> int:
    from ..io.camera import check_camera
    from ..io.daq import check_daq

    rows = []
    if args.camera is not None:
        rows.append(check_camera(args.camera, args.width, args.height, args.fps))
    if args.daq:
        rows += check_daq(args.daq, _pair(args.emg_channels, "--emg-channels"), *_pair(args.ultrasound, "--ultrasound"),
                          sample_rate_hz=cfg.emg.sample_rate_hz)
    if args.hand and args.hand != "none":
        from ..hand import Hand, HandError

        try:
            with Hand(args.hand, config=cfg) as h:
                v = h.version_info
                s = h.status()
                rows.append((f"hand {args.hand}", True, f"{v.model} firmware {'.'.join(map(str, v.firmware))}, "
                             f"protocol {v.protocol}, fault {getattr(s.fault, 'name', s.fault)}"))
        except (HandError, OSError, ValueError) as exc:
            rows.append((f"hand {args.hand}", False, str(exc)))
    if not rows:
        raise CliError("--check: name at least one device (--camera, --daq, --hand)")
    w = max(len(r[0]) for r in rows)
    for name, ok, detail in rows:
        print(f"{name:<{w}}  {'OK  ' if ok else 'FAIL'}  {detail}")
    return 0 if all(ok for _, ok, _ in rows) else 1


def run(args: argparse.Namespace) -> int:
    from ..config import load_config

    cfg = load_config(args.config)
    if args.check:
        return _check(args, cfg)
    from .. import Camera, Vision
    from ..controller import Controller

    if args.replay:
        from ..io.record import ReplayDistance, ReplayEmg, ReplayFrames, Session

        s = Session(args.replay)
        emg = ReplayEmg(s)
        # the replayed frames and readings follow the replaying controller's perception clock
        cam_src = ReplayFrames(s, clock=lambda: ctl.perceive_t_s)
        us_src = ReplayDistance(s, clock=lambda: ctl.perceive_t_s)
        first = cam_src.at(float("inf"))
        if first is None:
            raise CliError(f"{args.replay}: the session has no frames")
        h, w = first.image.shape[:2]
    else:
        if not (args.daq and args.camera is not None and args.hand):
            raise CliError("live run needs --camera, --daq and --hand (or --replay DIR; --check to test devices)")
        from ..io.background import LatestFrame, LatestPing
        from ..io.camera import CvCamera
        from ..io.daq import NidaqEmg, NidaqUltrasound

        emg = NidaqEmg(args.daq, _pair(args.emg_channels, "--emg-channels"), sample_rate_hz=cfg.emg.sample_rate_hz,
                       terminal=args.terminal)
        trig, echo = _pair(args.ultrasound, "--ultrasound")
        us_src = LatestPing(NidaqUltrasound(args.daq, trig, echo, min_period_s=cfg.control.ultrasound_period_s))
        cam = CvCamera(args.camera, width=args.width, height=args.height, fps=args.fps)
        cam_src = LatestFrame(cam)
        w, h = args.width or 640, args.height or 480
    if args.hand in (None, "none"):
        hand = LogHand()
    else:
        from ..hand import Hand

        hand = Hand(args.hand, config=cfg)
    recorder = None
    if args.record:
        from dataclasses import asdict

        from ..io.record import Recorder

        recorder = Recorder(args.record, sample_rate_hz=cfg.emg.sample_rate_hz,
                            config={k: asdict(v) for k, v in cfg.sections.items() if hasattr(v, "__dataclass_fields__")})
    vision = Vision(Camera().scaled(w, h), cfg)
    opened = []
    try:
        for src in (emg, cam_src, us_src):
            src.open()
            opened.append(src)
        from ..controller import EventLog

        ctl = Controller(emg=emg, vision=vision, hand=hand, camera=cam_src, ultrasound=us_src, config=cfg,
                         mode=args.mode, recorder=recorder, log=EventLog(max_events=100_000))

        def show(e):
            if e["kind"] == "transition" and (e["action"] != "NONE" or e["source"] != e["target"]):
                g = f" {e['grasp']}" if e.get("grasp") else ""
                why = f" ({e['fail']})" if e.get("fail") else ""
                print(f"{e['t_s']:10.3f}  {e['source']:>10} --{e['event']}--> {e['target']:<10} {e['action']}{g}{why}")
            elif e["kind"] == "latency":
                print(f"{e['t_s']:10.3f}  trigger -> preshape on the wire: {1e3 * e['wire_latency_s']:.1f} ms")
            elif e["kind"] == "hand_error":
                print(f"{e['t_s']:10.3f}  HAND ERROR on {e['action']}: {e['error']}")

        ctl.log.sinks.append(show)
        t_stop = None
        while True:
            try:
                ctl.step()
            except EOFError:
                print("end of the recorded session")
                break
            if args.duration is not None:
                t_stop = t_stop if t_stop is not None else ctl.now_s + args.duration
                if ctl.now_s >= t_stop:
                    break
    except KeyboardInterrupt:
        print("stopped")
    finally:
        for src in reversed(opened):
            src.close()
        if recorder is not None:
            recorder.close()
        if hasattr(hand, "disconnect"):
            hand.disconnect()
    return 0
