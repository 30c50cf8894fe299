"""Watching in a browser: live matches (``soccer-marl watch``) and stored replays
(``soccer-marl replay --web``) in MuJoCo Studio's web viewer (:mod:`soccer_marl.web.studio`)."""

#: The port the viewer serves on unless told (watch, replay --web, league serve's replays).
DEFAULT_PORT = 8080
