"""A pseudo-terminal that plays a serial device: the sim writes, a node opens the other end."""
import errno
import os
import tty


class PtyPort:
    """Open a pty pair; the slave end is the "device" another process opens by path.

    Parameters
    ----------
    link : str or None
        If given, a symlink to the slave device is made there (replacing a
        stale one), so launch files can name a fixed path.

    The master is non-blocking: while nobody reads, writes that do not fit
    are dropped and counted (a serial line does not wait either).
    """

    def __init__(self, link=None):
        self.master, self.slave = os.openpty()
        # Raw: no newline translation or echo in the pty's line discipline,
        # before any reader configures it.
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)
        self.link = link
        self.dropped_bytes = 0
        if link:
            try:
                os.unlink(link)
            except FileNotFoundError:
                pass
            os.symlink(self.path, link)

    def write(self, data):
        """Write ``data``; return how many bytes went out (the rest is dropped)."""
        try:
            sent = os.write(self.master, data)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EIO):
                raise
            sent = 0
        self.dropped_bytes += len(data) - sent
        return sent

    def close(self):
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.link and os.path.islink(self.link) and os.readlink(self.link) == self.path:
            os.unlink(self.link)
