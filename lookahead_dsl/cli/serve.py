"""``lookahead serve FILE``: the permit server for the spec's robots.

Prints one line per permit and report as the run goes, and exits 0 when every
robot is delivered, 1 when the run blocks or the log cannot be written
(docs/host.md, docs/protocol.md).  Every string a client sent is printed
escaped (:func:`shown`): a robot cannot steer the operator's terminal.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from ..diagnostics import Diagnostic, DiagnosticError
from ..semantics.model import Model, fleet
from ..semantics.options import GUARDS, ON_SILENCE, TRANSPORTS
from . import _output

if TYPE_CHECKING:  # the host is imported when `serve` runs, not for every command
    from .. import api
    from ..host import ServeResult, ServerOptions
    from ..host.journal import Record
else:
    from ._api import api


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "serve",
        help="serve permits to the robots (the online supervisor on the host)",
        description="Run the online supervisor as a permit server for the robots of FILE "
        "(JSON lines over TCP, or EV3 mailboxes over Bluetooth).",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec with a warehouse and robots")
    p.add_argument("--host", default=None, help="address to bind (default: the spec's, 127.0.0.1)")
    p.add_argument(
        "--port", type=_output.port_number(any_port=True), default=None, help="port (default: the spec's, 5050; 0: any)"
    )
    p.add_argument("--log", metavar="RUN.jsonl", default=None, help="append every permit and report here")
    p.add_argument(
        "--resume",
        metavar="RUN.jsonl",
        default=None,
        help="continue the run recorded in this log (and keep logging to it)",
    )
    p.add_argument(
        "--view-port",
        type=_output.port_number(any_port=True),
        default=None,
        metavar="P",
        help="serve the live view on this port (0: any)",
    )
    p.add_argument(
        "--transport",
        choices=(*TRANSPORTS, "mailbox-tcp"),
        default=None,
        help="tcp (JSON lines), bluetooth (EV3 mailboxes over RFCOMM), or mailbox-tcp "
        "(mailbox frames over TCP, for simulators)",
    )
    p.add_argument(
        "--heartbeat",
        type=_seconds,
        default=None,
        metavar="S",
        help="heartbeat period in seconds (default: the spec's)",
    )
    p.add_argument(
        "--on-silence",
        choices=ON_SILENCE,
        default=None,
        help="what to do with a robot silent for 3 periods (default: the spec's)",
    )
    p.add_argument(
        "--guard",
        choices=GUARDS,
        default=None,
        help="the blocking answer of the online supervisor (default: the spec's "
        "`guard`, or rescue when its lookahead line names none)",
    )
    p.add_argument(
        "--max-clients",
        type=_output.positive_number("--max-clients"),
        default=None,
        metavar="N",
        help="connections open at once (default: the spec's robots + 64; at least its robots)",
    )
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


def shown(text: str, limit: int = 200) -> str:
    """``text`` safe for a terminal: anything but printable ASCII is escaped
    (``\\x1b``, ``\\ud800``), and it is cut to ``limit`` characters."""
    out = []
    for ch in text[:limit]:
        code = ord(ch)
        if ch == "\\":
            out.append("\\\\")
        elif 0x20 <= code < 0x7F:
            out.append(ch)
        elif code < 0x100:
            out.append(f"\\x{code:02x}")
        else:
            out.append(f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
    return "".join(out) + ("..." if len(text) > limit else "")


def line(rec: Record) -> str | None:
    """The printed line for a log record, or None for records not printed."""
    kind = rec.kind
    if kind == "permit":
        return (
            f"permit  robot {rec['robot']} seq {rec['seq']}: event {rec['event']}, "
            f"{rec['dir']} {rec['from']} -> {rec['to']}"
        )
    if kind == "done":
        return (
            f"done    robot {rec['robot']} seq {rec['seq']} at {rec['cell']}: "
            f"event {rec['event']} fired ({rec['count']} so far)"
        )
    if kind == "fault":
        return f"fault   robot {rec['robot']} seq {rec['seq']}: {shown(rec['reason'])}"
    if kind == "silent":
        return f"silent  robot {rec['robot']} at {rec['cell']}: stopped, then {rec['then']}"
    if kind == "remove":
        return f"removed robot {rec['robot']}; obstacles now at {rec['cells']}"
    if kind == "changed":
        return "change  " + "; ".join(rec["what"])
    return None


def rejection_line(rec: Record) -> str | None:
    """The standard error line for a rejection or a summary of rejections."""
    if rec.kind == "rejected":
        return f"rejected {shown(rec['peer'])}: {shown(rec['reason'])}"
    if rec.kind == "rejections":
        who = shown(rec["peer"]) + (f" (robot {rec['robot']})" if rec["robot"] is not None else "")
        counts = ", ".join(f"{shown(k, 80)} {n}" for k, n in rec["counts"].items())
        return f"rejected {who}: {sum(rec['counts'].values())} more in {rec['seconds']:.1f} s ({counts})"
    return None


def _printer(quiet: bool) -> Callable[[Record], None]:
    def report(rec: Record) -> None:
        text = rejection_line(rec)
        if text:
            print(text, file=sys.stderr, flush=True)
            return
        text = None if quiet else line(rec)
        if text:
            print(text, flush=True)

    return report


def server_options(model: Model, args: argparse.Namespace) -> ServerOptions:
    """The spec's host settings with the command line's overrides."""
    from ..host import ServerOptions

    h = model.host
    return ServerOptions(
        host=args.host if args.host is not None else h.address,
        port=args.port if args.port is not None else h.port,
        heartbeat=args.heartbeat if args.heartbeat is not None else h.heartbeat,
        on_silence=args.on_silence or h.on_silence,
        transport=args.transport or h.transport,
        max_clients=args.max_clients,
    )


def run(args: argparse.Namespace) -> int:
    from ..host import serve

    model = api.load(args.file)
    if model.warehouse is None or not model.robots:
        raise DiagnosticError(
            Diagnostic(
                "E852",
                f"{args.file} has no warehouse robots to serve",
                None,
                "add a `warehouse { ... }` block and robots",
            )
        )
    if args.resume and not Path(args.resume).is_file():
        raise DiagnosticError(
            Diagnostic(
                "E853",
                f"cannot resume: no run log at `{args.resume}`",
                None,
                "give the --log file of the interrupted run",
            )
        )
    options = server_options(model, args)
    robots = [r.id for r in fleet(model)]
    if args.max_clients is not None and args.max_clients < len(robots):
        return _output.usage_error(
            "serve", f"--max-clients {args.max_clients} is below the spec's {len(robots)} robots"
        )

    def started(port: int, view_port: int | None) -> None:
        where = f"listening on {options.host}:{port} ({options.transport})"
        if view_port is not None:
            where += f", live view on http://{options.host}:{view_port}/"
        print(where, flush=True)
        warn_open_robots(model, f"{options.host}:{port}")

    import asyncio  # with the host, not for every command

    try:
        result = asyncio.run(
            serve(
                model,
                options,
                log=args.log,
                resume=args.resume,
                view_port=args.view_port,
                report=_printer(args.quiet),
                guard=args.guard,
                started=started,
            )
        )
    except OSError as exc:
        if exc.filename is not None:  # the log or the resume file: E901 from the dispatcher
            raise
        why = exc.strerror if exc.strerror and exc.strerror.startswith("the live view") else exc
        where = "" if why is not exc else f" on {options.host}:{options.port}"
        print(f"error: cannot serve{where}: {why}", file=sys.stderr)
        return 2
    if result.log_failure is not None:
        raise DiagnosticError(log_failure(result, args))
    print(summary(result), flush=True)
    if result.outcome == "blocked":
        print(f"blocked: {result.reason or 'no move is possible'}", file=sys.stderr)
        return 1
    if result.outcome == "error":
        print(f"error: {result.reason}", file=sys.stderr)
        return 1
    if result.outcome == "stopped":
        log = args.log or args.resume
        then = f"; continue the run: lookahead serve {args.file} --resume {log}" if log else ""
        print("stopped: interrupted" + then, file=sys.stderr)
        return 1
    return 0


def warn_open_robots(model: Model, where: str) -> None:
    """A warning for the robots without a token: anyone can claim them."""
    ids = [r.id for r in fleet(model) if not r.token]
    if ids:
        many = len(ids) > 1
        print(
            f"warning: robot{'s' * many} {', '.join(map(str, ids))} {'have' if many else 'has'} no "
            f"token: any client that can reach {where} can claim {'them' if many else 'it'} "
            "(give each robot a `token` in the spec)",
            file=sys.stderr,
            flush=True,
        )


def summary(result: ServeResult) -> str:
    """The last line: the outcome and the server's figures."""
    from ..host.run import percentile

    med, mx = result.latency()
    text = (
        f"{result.outcome}: {result.events_fired} events fired; decision latency "
        f"median {med * 1000:.2f} ms, p99 {result.latency_p99() * 1000:.2f} ms, max {mx * 1000:.2f} ms"
    )
    own, cpu = result.host_share(), result.stats.cpu
    if own:
        text += (
            f" (outside the supervisor: p99 {percentile(own, 0.99) * 1000:.2f} ms, "
            f"max {max(own) * 1000:.2f} ms; CPU time p50 {percentile(cpu, 0.5) * 1000:.2f} ms, "
            f"p99 {percentile(cpu, 0.99) * 1000:.2f} ms)"
        )
    wire = result.stats.to_permit
    if wire:
        text += (
            f"; from a done to its permits sent p50 {percentile(wire, 0.5) * 1000:.2f} ms, "
            f"p99 {percentile(wire, 0.99) * 1000:.2f} ms"
        )
    if result.removed:
        text += f"; removed robots {', '.join(map(str, result.removed))}"
    st = result.stats
    if st.rejected:
        text += f"; {st.rejected:,} rejected of {st.connections:,} connections" + (
            f" ({st.refused_busy:,} closed as server busy)" if st.refused_busy else ""
        )
    return text


def log_failure(result: ServeResult, args: argparse.Namespace) -> Diagnostic:
    """E856: the run stopped because its log could not be written."""
    exc = result.log_failure
    assert exc is not None
    log = args.log or args.resume
    return Diagnostic(
        "E856",
        f"cannot write the run log `{log}`: {exc.strerror or exc}; the run stopped after "
        f"{result.events_fired} events, every robot was told to stop, and nothing was sent that "
        "the log does not hold",
        None,
        f"make room, then continue the run: lookahead serve {args.file} --resume {log}",
    )
