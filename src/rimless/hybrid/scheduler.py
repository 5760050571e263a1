"""The address of an existing Dask scheduler, checked by a handshake before any work.

Light on imports (the command line checks ``--scheduler`` while it parses, before the
engine loads).
"""

from __future__ import annotations

import struct
import time
from typing import Any

from rimless.hybrid.params import ParameterError, short_repr

__all__ = ["check_scheduler", "SCHEDULER_SCHEMES", "SCHEDULER_TIMEOUT"]

SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")
SCHEDULER_TIMEOUT = 5.0  # [s] to reach the scheduler and read its handshake
# A Dask scheduler's first message (its handshake: versions, compression, pickle
# protocol) is a few hundred bytes; a length beyond this is not a Dask peer talking.
_HANDSHAKE_MAX = 1 << 20


def _recv_exactly(sock: Any, n: int, deadline: float) -> bytes:
    buf = b""
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("timed out")
        sock.settimeout(left)
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("the connection was closed")
        buf += chunk
    return buf


def check_scheduler(address: Any, timeout: float = SCHEDULER_TIMEOUT) -> str:
    """``address`` if a Dask scheduler answers there within ``timeout`` seconds.

    ParameterError otherwise, before any work: not an address ``scheme://HOST:PORT``
    (``SCHEDULER_SCHEMES``), nothing listening, or (tcp) a peer that does not open with a
    Dask handshake in time. Dask's own client reads the first 8 bytes of any peer as a
    frame length and allocates it, and waits for ever on a peer that sends nothing: an
    HTTP server hung a sweep, and garbage ended it "out of memory". Here the handshake's
    length must be plausible (< 1 MiB) and its frames must carry Dask's handshake keys.
    """
    import socket
    from urllib.parse import urlsplit

    if not isinstance(address, str) or not address.strip():
        raise ParameterError(f"scheduler: expected an address like tcp://HOST:PORT, "
                             f"received {short_repr(address)}")
    u = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        port = u.port
    except ValueError:
        port = None
    if u.scheme not in SCHEDULER_SCHEMES or not u.hostname or port is None:
        raise ParameterError(f"scheduler: expected an address like tcp://HOST:PORT "
                             f"(schemes {', '.join(SCHEDULER_SCHEMES)}), received "
                             f"{short_repr(address)}")
    where = f"scheduler {address!r}: no Dask scheduler at {u.hostname}:{port}"
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((u.hostname, port), timeout=timeout)
    except OSError as exc:
        raise ParameterError(f"{where} within {timeout:g} s ({exc.strerror or type(exc).__name__})"
                             ) from None
    with sock:
        if u.scheme != "tcp":  # TLS and websockets: the connection only (no raw frames)
            return address
        try:
            (n,) = struct.unpack("=Q", _recv_exactly(sock, 8, deadline))
            if not 16 <= n <= _HANDSHAKE_MAX:
                raise ValueError(f"its first 8 bytes read as a frame length of {n} bytes")
            body = _recv_exactly(sock, n, deadline)
        except TimeoutError:
            raise ParameterError(f"{where}: the peer sent no Dask handshake within "
                                 f"{timeout:g} s (is it a Dask scheduler?)") from None
        except (OSError, ValueError) as exc:
            raise ParameterError(f"{where}: the peer does not speak Dask's protocol "
                                 f"({one_line(exc)})") from None
    if b"pickle-protocol" not in body:
        raise ParameterError(f"{where}: the peer's first message is not a Dask handshake")
    return address


def one_line(text: Any) -> str:
    return " ".join(str(text).split())
