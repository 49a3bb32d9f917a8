"""Command line (the top layer): Ctrl-C ends a command with one line and status 130."""

from __future__ import annotations

import os
import signal
import sys
import threading

from .._namespace import public_dir
from .status import EXIT_INTERRUPTED

__all__ = ["INTERRUPT_GRACE", "Interrupts", "interrupted", "watch_interrupts"]


def interrupted() -> int:
    print("somersault: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


#: Seconds a command may take to stop after Ctrl-C before it is ended outright.
INTERRUPT_GRACE = 2.0


class Interrupts:
    """What :func:`watch_interrupts` saw of Ctrl-C while a command ran.

    Attributes
    ----------
    received : bool
        True once a SIGINT has reached the process's handler. A library can
        swallow the ``KeyboardInterrupt`` the handler raises (CasADi's
        argument conversion does, when the signal lands inside it), and the
        command would then carry on; this flag still says it was
        interrupted.
    """

    def __init__(self) -> None:
        self.received = False
        self._stop = None

    def stop(self) -> None:
        """Stop watching: the handler there was before is back, the watching thread ends."""
        stop, self._stop = self._stop, None
        if stop is not None:
            stop()


def watch_interrupts() -> Interrupts:
    """Remember every Ctrl-C, and end the process within :data:`INTERRUPT_GRACE` s of one.

    In the main thread, SIGINT gets a handler that marks
    :attr:`Interrupts.received` and then does what the handler before it did
    (raise ``KeyboardInterrupt`` by default). Python runs that handler only
    between bytecodes, so an optimiser iterating in C for minutes (fatrop,
    after a stall) would hold a Ctrl-C until it returns; and where the
    ``KeyboardInterrupt`` is swallowed, the command would go on. Python's
    signal handler also writes the signal's number to a wakeup file
    descriptor at once; a thread waits on it and, if the command has not
    stopped by itself within the grace time, prints the one line and ends
    the process with status 130 (no file is being written then: the
    optimisers write none). Outside the main thread (which alone receives
    signals) nothing is watched.
    """
    watch = Interrupts()
    if threading.current_thread() is not threading.main_thread():
        return watch
    read, write = os.pipe()
    os.set_blocking(write, False)
    try:
        previous_fd = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    except ValueError:  # not the main interpreter
        os.close(read)
        os.close(write)
        return watch
    previous = signal.getsignal(signal.SIGINT)

    def handle(number, frame):
        watch.received = True
        if callable(previous):
            previous(number, frame)
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handle)
    done = threading.Event()

    def wait() -> None:
        # The thread closes the read end itself: closed by stop() while this
        # thread is about to read it, its number could be reused (by a pipe
        # of the next subprocess) and a byte read off that.
        try:
            while not done.is_set():
                received = os.read(read, 1)
                if not received:
                    return
                if received[0] == signal.SIGINT and not done.wait(INTERRUPT_GRACE):
                    # To the process's stderr itself: sys.stderr may be redirected to
                    # catch a solver's messages at this moment.
                    os.write(2, b"somersault: interrupted\n")
                    os._exit(EXIT_INTERRUPTED)
        except OSError:
            pass
        finally:
            os.close(read)

    threading.Thread(target=wait, name="somersault interrupt watch", daemon=True).start()

    def stop() -> None:
        done.set()
        signal.signal(signal.SIGINT, previous)
        signal.set_wakeup_fd(previous_fd)
        os.close(write)  # the watching thread's read returns empty, and it closes its end

    watch._stop = stop
    return watch

__dir__ = public_dir(__all__)
