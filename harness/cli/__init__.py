"""Command line: each command parses its arguments, calls one library function and prints what
it returns (imports are lazy, per command). One module per group of commands: ``model``
(params, demo, hbm, drivetrain, build, host-env, bench), ``sweeps`` (sweep, grid, map),
``jobs`` (compare, figures), ``docs`` (docs, pictures); ``common`` holds their shared options."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading

from harness.cli_checks import interrupted_message


def build_parser() -> argparse.ArgumentParser:
    from harness.cli import docs, jobs, model, sweeps

    parser = argparse.ArgumentParser(
        prog="python -m harness",
        description="Drive the Ravigneaux gear-set FMU through frequency sweeps, check it against "
        "the bundled harmonic-balance solver, and draw rattle maps; `python -m harness COMMAND "
        "--help` for each command.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for group in (model, docs, sweeps, jobs):
        group.add_commands(sub)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM (a batch scheduler, a container runtime, a CI timeout): answered as Ctrl-C is,
    so the run stops its workers, says what is saved, and leaves nothing behind."""


def _raise_terminated(signum, frame) -> None:
    raise Terminated()


@contextlib.contextmanager
def _sigterm_as_interrupt():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    from gearset.errors import ParameterError, SimulationError
    from gearset.kernel import HAVE_NUMBA, INTERPRETED_WARNING

    args = build_parser().parse_args(argv)
    if not HAVE_NUMBA:
        print(f"warning: {INTERPRETED_WARNING}", file=sys.stderr)
    try:
        with _sigterm_as_interrupt():
            return args.func(args)
    except ParameterError as exc:
        print(f"error: invalid {exc.context}: {'; '.join(exc.problems)}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(interrupted_message(getattr(args, "out", None), hasattr(args, "resume")), file=sys.stderr)
        return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)


__all__ = ["build_parser", "main"]
