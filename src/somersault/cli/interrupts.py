"""Command line (the top layer): Ctrl-C ends a command with one line and status 130."""

from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Callable

from .._namespace import public_dir
from .status import EXIT_INTERRUPTED

__all__ = ["INTERRUPT_GRACE", "interrupted", "watch_interrupts"]


def interrupted() -> int:
    print("somersault: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


#: Seconds a command may take to stop after Ctrl-C before it is ended outright.
INTERRUPT_GRACE = 2.0


def watch_interrupts() -> Callable[[], None]:
    """End the process within :data:`INTERRUPT_GRACE` s of Ctrl-C, even inside a long C call.

    Python raises KeyboardInterrupt only between bytecodes, so an optimiser
    iterating in C for minutes (fatrop, after a stall) would hold a Ctrl-C
    until it returns. Python's signal handler also writes the signal's number
    to a wakeup file descriptor at once; a thread waits on it and, if the
    command has not stopped by itself within the grace time, prints the one
    line and ends the process with status 130 (no file is being written
    then: the optimisers write none). Returns the function that stops
    watching. Only the main thread can watch (and receives signals).
    """
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    read, write = os.pipe()
    os.set_blocking(write, False)
    try:
        previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    except ValueError:  # not the main interpreter
        os.close(read)
        os.close(write)
        return lambda: None
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            try:
                received = os.read(read, 1)
            except OSError:
                return
            if not received:
                return
            if received[0] == signal.SIGINT and not done.wait(INTERRUPT_GRACE):
                # To the process's stderr itself: sys.stderr may be redirected to
                # catch a solver's messages at this moment.
                os.write(2, b"somersault: interrupted\n")
                os._exit(EXIT_INTERRUPTED)

    threading.Thread(target=watch, name="somersault interrupt watch", daemon=True).start()

    def stop() -> None:
        done.set()
        signal.set_wakeup_fd(previous)
        os.close(write)  # the watching thread's read returns empty and it ends
        os.close(read)

    return stop

__dir__ = public_dir(__all__)
