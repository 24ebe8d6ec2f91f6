"""What the commands that move a robot share for being seen and heard across machines: the
Zenoh flags (`--zenoh-listen`, `--zenoh-connect`, `--zenoh-config`) and `--foxglove`,
the network session they open, and what they attach to the run (docs/network.md)."""

from __future__ import annotations

import sys

from ..paths import input_path
from ..usage import UsageError

ENDPOINT_HELP = "e.g. tcp/127.0.0.1:7447"
FOXGLOVE_PORT = 8765


def zenoh_arguments(parser, role: str, flag: bool = False) -> None:
    """The Zenoh session's flags; `role` says what it is for, in the help. `flag`: also
    `--zenoh`, for the commands that only work across machines (`sw bridge`, `sw panel`)."""
    group = parser.add_argument_group(
        "across machines (Zenoh)",
        f"{role}. Sessions are peers (or a router's clients: --zenoh-mode client) with "
        "multicast scouting off: give where to listen or what to connect to. Commands and "
        "bridged boards' bytes travel in sessions signed with the secret in SW_ZENOH_SECRET "
        "(made and printed by the robot's command when unset and no board is bridged); use "
        "--zenoh-config for TLS and access control. Keys: docs/network.md.")
    if flag:
        group.add_argument("--zenoh", action="store_true",
                           help="over Zenoh (the default, and the only way today)")
    group.add_argument("--zenoh-listen", action="append", default=[], metavar="ENDPOINT",
                       help=f"listen for peers here ({ENDPOINT_HELP}; repeatable)")
    group.add_argument("--zenoh-connect", action="append", default=[], metavar="ENDPOINT",
                       help=f"connect to a peer or router here ({ENDPOINT_HELP}; repeatable)")
    group.add_argument("--zenoh-config", metavar="FILE",
                       help="a Zenoh JSON5 configuration to start from (TLS, access control)")
    group.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer",
                       help="peer: talk to the peers found directly (default); client: only "
                       "through the router --zenoh-connect names (a zenohd)")


def arguments(parser) -> None:
    """`sw run`, `sw go`, `sw teach`, `sw record`: Zenoh and Foxglove."""
    zenoh_arguments(parser, "publish telemetry, transitions and faults under sw/<robot>/, "
                            "take a remote e-stop and teaching commands, stop safely when a "
                            "remote operator or a bridged board is lost")
    parser.add_argument("--foxglove", nargs="?", const=("127.0.0.1", FOXGLOVE_PORT),
                        type=foxglove_address, metavar="[HOST:]PORT",
                        help="serve the live run to the Foxglove app (a WebSocket server, "
                        f"default 127.0.0.1:{FOXGLOVE_PORT}; open ws://HOST:PORT in Foxglove): "
                        "the robot in 3D, the chair's pose and path, every sensor and command, "
                        "the states, the thresholds as parameters")


def endpoints(args):
    from ..runtime.network import Endpoints, NetworkError

    config = input_path("--zenoh-config", getattr(args, "zenoh_config", None))
    try:
        return Endpoints(tuple(args.zenoh_listen), tuple(args.zenoh_connect), config,
                         args.zenoh_mode)
    except NetworkError as err:
        raise UsageError(str(err)) from None


def network_for(args, robot, make_secret: bool = True, out=None):
    """The Zenoh session the flags ask for, or None without any; a `NetworkError` when it
    cannot be opened. When the robot's side made the secret, it is printed for the
    operators and bridges to use."""
    from ..runtime.network import SECRET_ENV, Network

    where = endpoints(args)
    if not where:
        return None
    network = Network(where, robot.name, stale_after=robot.safety.stale_after_s,
                      make_secret=make_secret)
    out = out if out is not None else sys.stderr
    print(f"zenoh: {network.where()}; keys sw/{robot.name}/...", file=out, flush=True)
    if network.made_secret:
        print(f"zenoh: remote commands and bridged boards need "
              f"{SECRET_ENV}={network.secret.decode()}", file=out, flush=True)
    return network


def foxglove_address(text: str) -> tuple[str, int]:
    """`--foxglove [HOST:]PORT` -> (host, port), checked as the flags are parsed."""
    import argparse

    host, sep, port = text.rpartition(":")
    host = host.strip("[]") if sep else "127.0.0.1"
    number = int(port) if port.isdigit() and len(port) <= 5 else -1
    if not 0 <= number <= 65535 or not host:
        raise argparse.ArgumentTypeError(f"give [HOST:]PORT, e.g. 127.0.0.1:8765, not {text!r}")
    return host, number


class Live:
    """What one run shows across machines: the robot's link on the network, the Foxglove
    server; `finish(summary)` once the log has it."""

    def __init__(self, link=None, foxglove=None):
        self.link, self.foxglove = link, foxglove

    def finish(self, summary: dict) -> None:
        if self.link is not None:
            self.link.finish(summary)
        if self.foxglove is not None and self.foxglove.failed:
            from ..render import printable

            print(printable(f"warning: the Foxglove view stopped: {self.foxglove.failed}"),
                  file=sys.stderr)


def go_live(args, session, header: dict, operator=None) -> Live:
    """Attach to `session` (after the log) what the flags ask for: the network link
    (telemetry published, commands taken, operators watched) and the Foxglove server.
    `operator`: with `--panel zenoh`, the panel's (`zenoh_operator`), served by the link."""
    from ..runtime.session import SessionError

    link = fox = None
    if session.network is not None:
        from ..runtime.remote import RobotLink

        link = RobotLink(session.network)
        session.on_exit(link.close)
        if getattr(args, "panel", None) == "zenoh":
            link.serve_panel(operator.page, operator)
            operator.link = link
            session.on_exit(operator.finish)  # the page sees how it ended, then the link goes
        session.watch(link.check)
        link.start(header)
        session.attach(link)
    if getattr(args, "foxglove", None):
        from ..runtime.foxglove import FoxgloveLive

        host, port = args.foxglove
        try:
            fox = FoxgloveLive(session.robot, header, host, port)
        except OSError as err:
            raise SessionError(f"--foxglove: {err}") from None
        session.on_exit(fox.close)
        session.attach(fox)
        shown = f"[{host}]" if ":" in host else host
        print(f"foxglove: ws://{shown}:{fox.port} (Foxglove app: Open connection)",
              file=sys.stderr, flush=True)
    return Live(link, fox)


def check_panel(args) -> None:
    """`--panel zenoh` needs the network."""
    if getattr(args, "panel", None) == "zenoh" and not (args.zenoh_listen or args.zenoh_connect
                                                         or args.zenoh_config):
        raise UsageError("--panel zenoh teaches from `sw panel` on another machine: give "
                         "--zenoh-listen ENDPOINT (or --zenoh-connect ENDPOINT)")


def zenoh_operator(inner, session, page: str):
    """The page's operator `inner`, served across the network (`--panel zenoh`, by the
    link `go_live` attaches): the operator to teach with."""
    from ..panel.remote import ZenohOperator
    from ..runtime.network import SECRET_ENV

    print(f"panel over Zenoh: on the operator's machine, with the same {SECRET_ENV}, run "
          f"`sw panel --zenoh-connect ENDPOINT --robot-name {session.network.keys.robot}`",
          file=sys.stderr, flush=True)
    return ZenohOperator(inner, page)
