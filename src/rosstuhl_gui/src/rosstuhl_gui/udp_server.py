"""The UDP proxy's socket side: one receiving thread, one worker for calls into the Remote.

No rospy: the node passes a :class:`rosstuhl_gui.udp_proxy.ProxyCore`, a
log function and a shutdown test.  ``progress`` and ``keepalive`` are
answered by the receiving thread at once; every other command waits in a
bounded queue for the worker (the Remote may block for seconds, e.g. while
the recorder filters a session), so keep-alives are never delayed by them.
"""
import queue
import socket
import threading
import time

from .udp_protocol import MAX_DATAGRAM

__all__ = ["open_socket", "UdpServer"]


def open_socket(address, port):
    """A bound UDP socket that blocks without a timeout; raises OSError."""
    family = socket.AF_INET6 if ":" in address else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_DGRAM)
    # No timeout: rospy leaves a 60 s default socket timeout behind (it is set once a RosRemote
    # exists), and a proxy that hears nothing for a minute must keep listening.
    sock.settimeout(None)
    # A large receive buffer rides out bursts (the kernel caps it at net.core.rmem_max).
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    try:
        sock.bind((address, port))
    except OSError:
        sock.close()
        raise
    return sock


class UdpServer:
    """Serves a ProxyCore on a socket from two daemon threads.

    Parameters
    ----------
    sock : socket.socket
    core : ProxyCore
    log : callable (message str)
        Errors that must not end the threads.
    stopped : callable () -> bool
        True once the process shuts down.
    queue_size : int
        Commands waiting for the worker; more are answered ``busy``.
    """

    def __init__(self, sock, core, log=print, stopped=lambda: False, queue_size=16):
        self.sock, self.core, self.log, self.stopped = sock, core, log, stopped
        self.jobs = queue.Queue(maxsize=queue_size)
        self.threads = [threading.Thread(target=self._receive, daemon=True, name="udp_proxy receive"),
                        threading.Thread(target=self._work, daemon=True, name="udp_proxy worker")]

    def start(self):
        for t in self.threads:
            t.start()
        return self

    def close(self):
        self.jobs.put(None)
        self.sock.close()

    def _send(self, data, peer):
        try:
            self.sock.sendto(data, peer)
        except OSError as exc:
            self.log(f"cannot reply to {peer}: {exc}")

    def _work(self):
        while True:
            request = self.jobs.get()
            if request is None:
                return
            try:
                ok, value = self.core.answer(request, time.monotonic())
                # Stamped now, after the command ran: it may have outlasted the client's 2 s window.
                self._send(self.core.reply(request, ok, value, time.time()), request.peer)
            except Exception as exc:         # the worker must outlive any one request
                self.log(f"{request.cmd} from {request.peer} raised {type(exc).__name__}: {exc}")

    def _receive(self):
        while not self.stopped():
            try:
                data, peer = self.sock.recvfrom(MAX_DATAGRAM + 1)
            except socket.timeout:
                continue
            except OSError as exc:
                if self.stopped() or self.sock.fileno() < 0:
                    return
                self.log(f"receive failed: {exc}")
                time.sleep(0.05)
                continue
            try:
                self._dispatch(data, peer)
            except Exception as exc:         # never let one datagram end the receiving thread
                self.log(f"a datagram from {peer} raised {type(exc).__name__}: {exc}")

    def _dispatch(self, data, peer):
        request = self.core.receive(data, peer, time.time(), time.monotonic())
        if request is None:
            return
        if not self.core.is_slow(request):
            self._send(self.core.execute(request, time.time(), time.monotonic()), peer)
            return
        try:
            self.jobs.put_nowait(request)
        except queue.Full:
            self._send(self.core.reply(request, False, "busy: too many requests queued", time.time()), peer)
