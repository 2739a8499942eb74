"""Loaded into ``yade-batch`` (``yade-batch -L paddydem.batchboot``) by :mod:`paddydem.batch`.

1. Its status page on loopback only. yade-batch serves an HTML status page on port 9080 and up
   bound to all interfaces (``HTTPServer(('', port), ...)``). Its class was imported before ``-L``
   modules run, so the bind method of the shared class is patched instead of the name: an empty or
   wildcard host becomes 127.0.0.1. The page stays available locally (http://127.0.0.1:9080).
2. It dies with the study driver, and takes its jobs along. yade-batch runs in its own session
   (the driver starts it so, to be able to stop it and its jobs as one group), and its jobs run in
   that group (``os.system``). A ``kill -9`` of the driver cannot be caught, so without this the
   orphaned yade-batch went on running the study's jobs beside the resumed study, and runs were
   made twice (seen in CI, 2026-12-15). With ``PADDYDEM_BATCH_PARENT`` set (the driver's pid), the
   kernel sends yade-batch SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``), and on
   SIGTERM yade-batch stops its whole group: SIGTERM, then SIGKILL after a grace period.
"""
import ctypes
import http.server
import os
import signal
import time

_real_server_bind = http.server.HTTPServer.server_bind
PR_SET_PDEATHSIG = 1
#: seconds between SIGTERM and SIGKILL to the group [s]
GRACE_S = 3.0


def _server_bind_loopback(self):
    host, port = self.server_address[:2]
    if host in ("", "0.0.0.0"):
        self.server_address = ("127.0.0.1", port)
    _real_server_bind(self)


http.server.HTTPServer.server_bind = _server_bind_loopback


def _stop_group(signum=None, frame=None):
    """Stop this process group (yade-batch and its jobs), yade-batch last."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        os.killpg(0, signal.SIGTERM)
        time.sleep(GRACE_S)
    finally:
        os.killpg(0, signal.SIGKILL)


def _die_with_parent():
    parent = os.environ.get("PADDYDEM_BATCH_PARENT")
    if not parent or os.getpgrp() != os.getpid():
        return      # not started by paddydem.batch as a group leader: leave the group alone
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
        return
    signal.signal(signal.SIGTERM, _stop_group)
    if os.getppid() != int(parent):     # the driver died before the line above
        _stop_group()


_die_with_parent()
