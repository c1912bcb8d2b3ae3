"""``lookahead firmware FILE -o DIR [--transport tcp|bluetooth] [--host H]
[--port P] [--token T]``: one EV3 MicroPython program per robot, with a
README each (DIR/robot1/main.py, DIR/robot1/README.md, ...)."""

from __future__ import annotations

import argparse
import sys

from ..semantics.options import TRANSPORTS
from . import _output


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "firmware",
        help="generate one EV3 MicroPython program per robot",
        description="Write DIR/robotK/main.py (EV3 MicroPython v2.0) and DIR/robotK/README.md "
        "for every robot of the spec. The host settings come from the spec's `host` block; "
        "the options override them.",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec with a warehouse and robots")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="folder to write into")
    p.add_argument("--transport", choices=TRANSPORTS, help="how the robots reach the host")
    p.add_argument(
        "--host",
        type=_host,
        metavar="H",
        help="host address (IP or name; for bluetooth the adapter's address, six hex pairs like 00:1A:7D:DA:71:13)",
    )
    p.add_argument(
        "--port", type=_output.port_number(any_port=False), metavar="P", help="TCP port of the permit server"
    )
    p.add_argument("--token", metavar="T", help="token every robot presents (overrides the spec's)")
    p.set_defaults(func=run)


def _host(text: str) -> str:
    if not text.strip() or any(c.isspace() for c in text.strip()):
        raise argparse.ArgumentTypeError(f"not a host address: {text!r}")
    return text.strip()


def _wrong_host(host: str, transport: str) -> str | None:
    """Why ``--host`` does not suit the transport, or None."""
    from ..codegen import BLUETOOTH_FORM, is_bluetooth_address

    if transport == "bluetooth" and not is_bluetooth_address(host):
        return (
            f"--host {host} is not a Bluetooth address: with the bluetooth transport give the "
            f"host's adapter address, {BLUETOOTH_FORM}"
        )
    if transport == "tcp" and is_bluetooth_address(host):
        return f"--host {host} is a Bluetooth address: with the tcp transport give an IP address or a host name"
    return None


def run(args: argparse.Namespace) -> int:
    from .. import api  # lazily: the language is loaded only when needed

    model = api.load(args.file)
    if args.host is not None:
        wrong = _wrong_host(args.host, args.transport or model.host.transport)
        if wrong:
            return _output.usage_error("firmware", wrong)
    warnings: list = []
    written = api.generate_firmware(
        model,
        args.output,
        transport=args.transport,
        host=args.host,
        port=args.port,
        token=args.token,
        warnings=warnings,
    )
    if warnings:
        _output.print_diagnostics(warnings)
    for path in written:
        print(path.as_posix())
    robots = len({p.parent for p in written})
    print(f"{robots} robot program{'s' if robots != 1 else ''} written to {args.output}", file=sys.stderr)
    return 0
