"""The one background thread each driver and emulator runs (start, stop event, join), and the
guard that keeps a failing callback or cycle from killing it silently."""
import logging
import threading
import traceback

log = logging.getLogger(__name__)


class Worker:
    """A daemon thread running ``target()``; ``target`` loops until :attr:`stopping` is set.

    ``start()`` clears the event and starts a new thread (no-op while one is alive); ``stop()``
    sets the event and joins the thread for at most ``join_timeout`` seconds.

    An exception escaping ``target`` ends the thread, but never silently: it is logged with its
    traceback, kept in :attr:`crashed` ("ExcType: message"; None while the thread has not
    died), and ``on_crash(exc)`` runs on the dying thread (the chassis driver sends zero speed
    and shows the error in its status there).
    """

    def __init__(self, target, name, join_timeout=3.0, on_crash=None, logger=None):
        self._target = target
        self.name = name
        self.join_timeout = float(join_timeout)  # [s]
        self.stopping = threading.Event()
        self.on_crash = on_crash
        self.log = logger or log
        self.crashed = None
        self._thread = None

    @property
    def alive(self):
        return self._thread is not None and self._thread.is_alive()

    def start(self):
        if self.alive:
            return self
        self.stopping.clear()
        self.crashed = None
        self._thread = threading.Thread(target=self._main, name=self.name, daemon=True)
        self._thread.start()
        return self

    def _main(self):
        try:
            self._target()
        except BaseException as exc:  # noqa: B902 - the thread is dying: record why, whatever it is
            self.crashed = "%s: %s" % (type(exc).__name__, exc)
            self.log.error("%s: worker thread stopped by an exception: %s\n%s", self.name, self.crashed,
                           traceback.format_exc())
            if self.on_crash is not None:
                try:
                    self.on_crash(exc)
                except Exception as exc2:  # the handler must not hide the first error
                    self.log.error("%s: crash handler failed: %s", self.name, exc2)

    def stop(self):
        """Ask the thread to end and wait for it; True when it has ended."""
        self.stopping.set()
        thread, self._thread = self._thread, None
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=self.join_timeout)
            return not thread.is_alive()
        return True


class WorkerHealth:
    """Status of a driver's worker thread (``self._worker``, a Worker) and of the errors it
    survived (``self.errors``, an ErrorCounter), for the driver's status and its diagnostics."""

    @property
    def worker_error(self):
        """Why the worker thread died ("" while it runs, or after a normal stop())."""
        return ("driver thread stopped: " + self._worker.crashed) if self._worker.crashed else ""

    @property
    def last_callback_error(self):
        """The latest exception a callback or a cycle raised ("" if none)."""
        return self.errors.last

    def error_counts(self):
        """callback_errors and cycle_errors, for stats()."""
        return {"callback_errors": self.errors.counts.get("callback", 0),
                "cycle_errors": self.errors.counts.get("cycle", 0)}


class ErrorCounter:
    """Counts exceptions a worker caught and went on after (a failing user callback, an
    unexpected error in one cycle). The first of each kind is logged with its traceback, later
    ones once per ``log_every`` occurrences, so a callback failing at 50 Hz cannot flood the log."""

    def __init__(self, name, logger=None, log_every=100):
        self.name = name
        self.log = logger or log
        self.log_every = int(log_every)
        self.counts = {}  # kind -> count
        self.last = ""  # "kind: ExcType: message" of the latest one

    def record(self, kind, exc):
        n = self.counts.get(kind, 0) + 1
        self.counts[kind] = n
        self.last = "%s: %s: %s" % (kind, type(exc).__name__, exc)
        if n == 1:
            self.log.error("%s: %s raised %s (the worker goes on)\n%s", self.name, kind, self.last,
                           traceback.format_exc())
        elif n % self.log_every == 0:
            self.log.error("%s: %s has failed %d times; last: %s", self.name, kind, n, self.last)

    def call(self, kind, fn, *args):
        """fn(*args); an Exception is recorded, not raised."""
        try:
            fn(*args)
        except Exception as exc:
            self.record(kind, exc)

    @property
    def total(self):
        return sum(self.counts.values())
