"""A serial port that reopens itself: USB adapters vanish and come back."""
import time

import serial


class SerialLink:
    """Read from ``port`` (a device path or a pyserial URL); reopen after any failure.

    :meth:`read` never raises for I/O trouble: it returns ``b""`` and tries to
    reopen the port at most every ``reconnect_s`` seconds.
    """

    def __init__(self, port, baud=115200, reconnect_s=1.0, read_timeout=0.05):
        self.port, self.baud = port, baud
        self.reconnect_s, self.read_timeout = reconnect_s, read_timeout
        self.serial = None
        self.opens = 0
        self.next_try = 0.0
        self.last_error = None

    @property
    def connected(self):
        return self.serial is not None

    @property
    def reconnects(self):
        return max(0, self.opens - 1)

    def _open(self):
        now = time.monotonic()
        if now < self.next_try:
            time.sleep(min(self.read_timeout, self.next_try - now))
            return False
        self.next_try = now + self.reconnect_s
        try:
            self.serial = serial.serial_for_url(self.port, self.baud, timeout=self.read_timeout)
        except (serial.SerialException, OSError, ValueError) as exc:
            self.last_error = str(exc)
            return False
        self.opens += 1
        return True

    def read(self):
        """Whatever bytes arrived within the read timeout (at least one is waited for)."""
        if self.serial is None and not self._open():
            return b""
        try:
            first = self.serial.read(1)
            rest = self.serial.read(self.serial.in_waiting) if first else b""
            return first + rest
        except (serial.SerialException, OSError) as exc:
            self.last_error = str(exc)
            self.close()
            return b""

    def modem_line(self, name):
        """The level of modem status line ``name`` ("cd", "cts", "dsr", "ri").

        Raises OSError when the port is not open (yet) or the line cannot be
        read; the port is then closed and reopened on a later call.
        """
        if name not in ("cd", "cts", "dsr", "ri"):
            raise ValueError(f"not a modem status line: {name!r}")
        if self.serial is None and not self._open():
            raise OSError(f"{self.port}: not open ({self.last_error})")
        try:
            return bool(getattr(self.serial, name))
        except (serial.SerialException, OSError) as exc:
            self.last_error = str(exc)
            self.close()
            raise OSError(f"{self.port}: cannot read {name}: {exc}") from None

    def close(self):
        if self.serial is not None:
            try:
                self.serial.close()
            except (serial.SerialException, OSError):
                pass
            self.serial = None
