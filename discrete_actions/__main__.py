"""``python -m discrete_actions``: see ``discrete_actions.cli``.

A Ctrl-C or SIGTERM while the command line is still importing (numpy, the simulator) is one
line and exit 130 or 143, as it is later (``cli.run_command``), never a traceback."""

import signal
import sys


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


signal.signal(signal.SIGTERM, _terminated)  # as files.exit_on_sigterm does, before its import
try:
    from .checks import DiscreteActionsError
    from .files import fault

    try:
        fault("startup")  # the tests' hook: a signal during the imports
    except DiscreteActionsError as e:  # a malformed hook: one line, exit 2 (bad input)
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    from .cli import main
except KeyboardInterrupt:
    print("interrupted", file=sys.stderr)
    sys.exit(130)
except SystemExit as e:
    if e.code == 143:
        print("terminated", file=sys.stderr)
    raise


def _quiet() -> None:
    """The command is over (its files whole, its line printed): a signal now, during the
    interpreter's shutdown, would only print "Exception ignored" noise or kill the process by
    the signal. Ignore it."""
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)


def _leave(code: int) -> None:
    """Exit with ``code``, signals ignored (``_quiet``). CPython remembers a KeyboardInterrupt
    that passed through C code (an import in an extension) even once it was handled, and at
    exit kills the process by SIGINT (-2) instead of exiting 130: after an interrupt the command
    has cleaned up (its files whole, its line printed), so run the exit handlers, flush, and
    leave with the exit code the contract gives."""
    _quiet()
    if code == 130:
        import atexit
        import os

        atexit._run_exitfuncs()  # noqa: SLF001 -- what sys.exit would run; no public equivalent
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


try:
    code = main()
except KeyboardInterrupt:  # a second Ctrl-C while the first one's line was printed
    _leave(130)
except SystemExit:
    _quiet()
    raise
_leave(code)
