"""`sw panel`: the web teaching panel on the operator's machine, for a robot on another
(`sw teach --panel zenoh`, `sw record --panel zenoh` there), reached over Zenoh."""

from __future__ import annotations

import signal
import threading

from ..usage import EXIT_OK, UsageError
from . import live, options


def arguments(parser) -> None:
    parser.description = (
        "Serve the web teaching panel here for a robot that teaches on another machine (`sw "
        "teach --panel zenoh`, or `sw record --panel zenoh`): the page is this machine's "
        "(loopback by default, with its own token), every message it sends is signed with "
        "SW_ZENOH_SECRET and validated again by the robot, whose answer the page shows. "
        "Its e-stop reaches the robot at once; this panel going away (Ctrl-C, a crash, the "
        "network) is a safe stop there. Ends when the robot's session does.")
    live.zenoh_arguments(parser, "where the robot's session is", flag=True)
    parser.add_argument("--robot-name", default="musashi_olegs", metavar="NAME",
                        help="the robot's name in its keys, sw/NAME/... (default: "
                        "musashi_olegs)")
    parser.add_argument("--wait", type=options.seconds, metavar="S",
                        help="give up when no teaching session answers within S seconds "
                        "(default: wait until one does)")
    options.add_panel_server(parser)


def run(args) -> int:
    from ..panel.remote import RemoteOperator, RobotGone
    from ..panel.web import new_token, serve
    from ..runtime.network import Network, NetworkError

    where = live.endpoints(args)
    if not where:
        raise UsageError("give --zenoh-connect ENDPOINT (where the robot's command listens) "
                         "or --zenoh-listen ENDPOINT")
    try:
        network = Network(where, args.robot_name, make_secret=False)
    except NetworkError as err:
        raise UsageError(str(err)) from None
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *a: stop.set())
    operator = close = None
    try:
        print(f"zenoh: {network.where()}; waiting for {args.robot_name}'s teaching session",
              flush=True)
        try:
            operator = RemoteOperator(network, args.wait, stop)
        except RobotGone as err:
            if stop.is_set():  # SIGTERM while waiting: nothing to say
                return EXIT_OK
            raise UsageError(str(err)) from None
        token = args.token if args.token is not None else new_token()
        what = "recording" if operator.page == "record.html" else "teaching"
        close = serve(operator, None, token, args.host, args.port,
                      f"{args.robot_name}'s {what}", operator.page)
        while not stop.is_set() and not operator.gone:
            stop.wait(0.1)
        if operator.gone:
            stop.wait(1.0)  # the page shows how it ended before it closes
            print(f"{operator.gone}; the panel closes", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        if close is not None:
            close()
        if operator is not None:
            operator.close()
        network.close()
        signal.signal(signal.SIGTERM, previous)
    return EXIT_OK
