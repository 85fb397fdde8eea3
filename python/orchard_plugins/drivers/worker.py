"""The one background thread each driver and emulator runs (start, stop event, join)."""
import threading


class Worker:
    """A daemon thread running ``target()``; ``target`` loops until :attr:`stopping` is set.

    ``start()`` clears the event and starts a new thread (no-op while one is alive); ``stop()``
    sets the event and joins the thread for at most ``join_timeout`` seconds.
    """

    def __init__(self, target, name, join_timeout=3.0):
        self._target = target
        self.name = name
        self.join_timeout = float(join_timeout)  # [s]
        self.stopping = threading.Event()
        self._thread = None

    @property
    def alive(self):
        return self._thread is not None and self._thread.is_alive()

    def start(self):
        if self.alive:
            return self
        self.stopping.clear()
        self._thread = threading.Thread(target=self._target, name=self.name, daemon=True)
        self._thread.start()
        return self

    def stop(self):
        """Ask the thread to end and wait for it; True when it has ended."""
        self.stopping.set()
        thread, self._thread = self._thread, None
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=self.join_timeout)
            return not thread.is_alive()
        return True
