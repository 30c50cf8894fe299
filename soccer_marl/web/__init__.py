"""Watching in a browser: live matches (``soccer-marl watch``) and stored replays
(``soccer-marl replay --web``) in MuJoCo Studio's web viewer (:mod:`soccer_marl.web.studio`),
and what every server of the project shares: its default port, which hosts keep it on this
machine, the warning for one open to the network."""

from __future__ import annotations

import ipaddress

#: The port the viewer serves on unless told (watch, replay --web, league serve's replays).
DEFAULT_PORT = 8080
#: The hosts that open the viewer to every interface (Studio binds these or loopback only).
EVERYWHERE = ("0.0.0.0", "::")


def is_loopback(host: str) -> bool:
    """Whether ``host`` keeps a server on this machine (a host name other than localhost may
    resolve to any address: not)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def viewer_binds(host: str) -> bool:
    """Whether Studio's viewer can listen on ``host``: loopback or every interface, not one
    other address."""
    return is_loopback(host) or host in EVERYWHERE


def network_warning(what: str, host: str) -> str | None:
    """The one-line warning for ``what`` served on ``host`` open to the network (``""``: every
    interface); None on loopback."""
    if is_loopback(host):
        return None
    return (f"soccer-marl: warning: listening on {host or 'every interface'}: {what} is open "
            f"to the network, over plain HTTP, without authentication")
