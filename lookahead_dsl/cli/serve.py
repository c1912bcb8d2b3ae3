"""``lookahead serve FILE``: the permit server for the spec's robots.

Prints one line per permit and report as the run goes, and exits 0 when every
robot is delivered, 1 when the run blocks (docs/host.md, docs/protocol.md).
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path
from typing import Any

from .. import api
from ..diagnostics import Diagnostic, DiagnosticError
from ..semantics.model import Model
from ..semantics.options import GUARDS, ON_SILENCE, TRANSPORTS
from . import _output


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "serve",
        help="serve permits to the robots (the online supervisor on the host)",
        description="Run the online supervisor as a permit server for the robots of FILE "
        "(JSON lines over TCP, or EV3 mailboxes over Bluetooth).",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec with a warehouse and robots")
    p.add_argument("--host", default=None, help="address to bind (default: the spec's, 127.0.0.1)")
    p.add_argument("--port", type=_output.port_number(any_port=True), default=None,
                   help="port (default: the spec's, 5050; 0: any)")
    p.add_argument("--log", metavar="RUN.jsonl", default=None, help="append every permit and report here")
    p.add_argument("--resume", metavar="RUN.jsonl", default=None,
                   help="continue the run recorded in this log (and keep logging to it)")
    p.add_argument("--view-port", type=_output.port_number(any_port=True), default=None, metavar="P",
                   help="serve the live view on this port (0: any)")
    p.add_argument("--transport", choices=(*TRANSPORTS, "mailbox-tcp"), default=None,
                   help="tcp (JSON lines), bluetooth (EV3 mailboxes over RFCOMM), or mailbox-tcp "
                   "(mailbox frames over TCP, for simulators)")
    p.add_argument("--heartbeat", type=_seconds, default=None, metavar="S",
                   help="heartbeat period in seconds (default: the spec's)")
    p.add_argument("--on-silence", choices=ON_SILENCE, default=None,
                   help="what to do with a robot silent for 3 periods (default: the spec's)")
    p.add_argument("--guard", choices=GUARDS, default=None,
                   help="the blocking answer of the online supervisor (default: the spec's "
                   "`guard`, or rescue when its lookahead line names none)")
    p.add_argument("--quiet", action="store_true", help="print only the outcome")
    p.set_defaults(func=run)


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError("the heartbeat must be positive")
    return value


def line(rec: dict[str, Any]) -> str | None:
    """The printed line for a log record, or None for records not printed."""
    kind = rec.get("kind")
    if kind == "permit":
        return (f"permit  robot {rec['robot']} seq {rec['seq']}: event {rec['event']}, "
                f"{rec['dir']} {rec['from']} -> {rec['to']}")
    if kind == "done":
        return (f"done    robot {rec['robot']} seq {rec['seq']} at {rec['cell']}: "
                f"event {rec['event']} fired ({rec['count']} so far)")
    if kind == "fault":
        return f"fault   robot {rec['robot']} seq {rec['seq']}: {rec['reason']}"
    if kind == "silent":
        return f"silent  robot {rec['robot']} at {rec['cell']}: stopped, then {rec['then']}"
    if kind == "remove":
        return f"removed robot {rec['robot']}; obstacles now at {rec['cells']}"
    if kind == "changed":
        return "change  " + "; ".join(rec["what"])
    return None


def _printer(quiet: bool):
    def report(rec: dict[str, Any]) -> None:
        if rec.get("kind") == "rejected":
            print(f"rejected {rec.get('peer')}: {rec.get('reason')}", file=sys.stderr, flush=True)
            return
        text = None if quiet else line(rec)
        if text:
            print(text, flush=True)
    return report


def server_options(model: Model, args: argparse.Namespace):
    """The spec's host settings with the command line's overrides."""
    from ..host import ServerOptions

    h = model.host
    return ServerOptions(
        host=args.host if args.host is not None else h.address,
        port=args.port if args.port is not None else h.port,
        heartbeat=args.heartbeat if args.heartbeat is not None else h.heartbeat,
        on_silence=args.on_silence or h.on_silence,
        transport=args.transport or h.transport,
    )


def run(args: argparse.Namespace) -> int:
    from ..host import serve

    model = api.load(args.file)
    if model.warehouse is None or not model.robots:
        raise DiagnosticError(Diagnostic("E852", f"{args.file} has no warehouse robots to serve",
                                         None, "add a `warehouse { ... }` block and robots"))
    if args.resume and not Path(args.resume).is_file():
        raise DiagnosticError(Diagnostic("E853", f"cannot resume: no run log at `{args.resume}`", None,
                                         "give the --log file of the interrupted run"))
    options = server_options(model, args)

    def started(port: int, view_port: int | None) -> None:
        where = f"listening on {options.host}:{port} ({options.transport})"
        if view_port is not None:
            where += f", live view on http://{options.host}:{view_port}/"
        print(where, flush=True)

    try:
        result = asyncio.run(serve(model, options, log=args.log, resume=args.resume,
                                   view_port=args.view_port, report=_printer(args.quiet),
                                   guard=args.guard, started=started))
    except OSError as exc:
        if exc.filename is not None:  # the log or the resume file: E901 from the dispatcher
            raise
        why = exc.strerror if exc.strerror and exc.strerror.startswith("the live view") else exc
        where = "" if why is not exc else f" on {options.host}:{options.port}"
        print(f"error: cannot serve{where}: {why}", file=sys.stderr)
        return 2
    med, mx = result.latency()
    summary = (f"{result.outcome}: {result.events_fired} events fired; decision latency "
               f"median {med * 1000:.2f} ms, max {mx * 1000:.2f} ms")
    if result.removed:
        summary += f"; removed robots {', '.join(map(str, result.removed))}"
    print(summary, flush=True)
    if result.outcome == "blocked":
        print(f"blocked: {result.reason or 'no move is possible'}", file=sys.stderr)
        return 1
    if result.outcome == "error":
        print(f"error: {result.reason}", file=sys.stderr)
        return 1
    return 0
