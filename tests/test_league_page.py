"""The league page: ``soccer-marl league report`` (HTML and figures of a small registry, every
name escaped, tournament matches linked to their replays) and ``soccer-marl league serve``
(only its own files, 404 for any other path however spelled, 127.0.0.1 by default, a port in
use refused in one line, nothing left behind when killed, replays started and stopped one at a
time), and the page in headless Chromium.

``python tests/test_league_page.py --record`` writes the docs' screenshot of the page,
``docs/figures/league_page.png``, by the browser test's own code.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from browser import (  # noqa: E402
    browser_page,
    colour_shares,
    free_port,
    http_get,
    image,
    listening,
    start,
    wait_for_port,
)

REPO = Path(__file__).resolve().parent.parent
SCREENSHOT = REPO / "docs" / "figures" / "league_page.png"
PNG = b"\x89PNG\r\n\x1a\n"
#: The members of the test league and their skill (the results follow it, with chance).
SKILL = {"frozen": -2.0, "blocker": -0.5, "scripted": 0.5, "ppo-g1": 0.0, "ppo-g2": 1.0,
         "ppo-g3": 1.8}
#: The tournament imported: its policies and its episodes' (blue, red) outcomes.
TOURNAMENT = ("scripted", "ppo-g3")
EPISODES = [("opponent_dribbled", "dribbled"), ("dribbled", "opponent_dribbled"),
            ("fell", "opponent_fell"), ("opponent_dribbled", "dribbled")]
#: Matches the served page lists (a short page for the screenshot).
SHOWN = 8


def make_league(folder: Path) -> tuple[Path, Path]:
    """A registry (three permanent members, a lineage of three learned ones, 150 matches) and
    an episode database with one tournament of four episodes imported into it; their paths."""
    from league.db import EpisodeDB
    from league.episodes import EpisodeResult, EpisodeSpec
    from league.registry import Match, Registry
    from league.tournament_import import import_tournament

    registry, db = folder / "league.sqlite", folder / "episodes.sqlite"
    rng = np.random.default_rng(0)
    with Registry(registry) as reg:
        parent = None
        for name in SKILL:
            learned = name.startswith("ppo")
            reg.add_member(name, "straight" if learned else name,
                           kind="learned" if learned else "permanent", parent=parent,
                           steps=200_000 * int(name[-1]) if learned else 0)
            parent = name if learned else None
        names, games = list(SKILL), []
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                for _ in range(10):
                    p = 1 / (1 + np.exp(SKILL[b] - SKILL[a]))
                    outcome = "draw" if rng.random() < 0.15 else "a" if rng.random() < p else "b"
                    games.append((a, b, outcome))
        order = rng.permutation(len(games))
        reg.record_matches(Match(f"league:test:{k}", *games[j][:2], outcome=games[j][2],
                                 end_kind="time_limit" if games[j][2] == "draw" else "dribble",
                                 steps=int(rng.integers(40, 400)), seconds=0.0)
                           for k, j in enumerate(order))
        with EpisodeDB(db) as episodes:
            tid = episodes.create_tournament("match", list(TOURNAMENT), 0, len(EPISODES), {})
            episodes.add_episodes(tid, [
                EpisodeResult(EpisodeSpec(k, k, *TOURNAMENT, "blue" if k % 2 == 0 else "red"),
                              blue, red, 100 + k, 10.0 + k, 0.0, 0.0)
                for k, (blue, red) in enumerate(EPISODES)])
        import_tournament(reg, db)
    return registry, db


@pytest.fixture(scope="module")
def league(tmp_path_factory):
    return make_league(tmp_path_factory.mktemp("league"))


def _run(capsys, *argv: object) -> str:
    from soccer_marl import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def _episode_ids(db: Path) -> list[int]:
    from league.db import EpisodeDB

    with EpisodeDB(db) as episodes:
        return episodes.episode_ids(episodes.tournaments()[0]["id"])


def _rows(page: str, table: str) -> list[list[str]]:
    """The body rows of the page's table ``table``, as cell markup."""
    body = re.search(rf'<table id="{table}">.*?<tbody>(.*?)</tbody>', page, re.S)
    assert body, f"no table {table}"
    return [re.findall(r"<td>(.*?)</td>", row) for row in re.findall(r"<tr>(.*?)</tr>",
                                                                     body.group(1))]


# -- the report -------------------------------------------------------------------------------
def test_report_writes_the_page_and_its_figures(league, tmp_path, capsys):
    registry, db = league
    out = _run(capsys, "league", "report", "--league", registry, "--db", db, "--out",
               tmp_path / "page")
    assert "index.html" in out and "payoff.png" in out
    page = (tmp_path / "page" / "index.html").read_text()
    members = _rows(page, "members")
    assert sorted(row[1] for row in members) == sorted(SKILL)
    assert members[0][1] == "ppo-g3" and members[-1][1] == "frozen"  # ranked by mu - 3 sigma
    assert "Nash weight" in page and "mu - 3 sigma" in page
    for name in ("ratings", "payoff", "nash"):
        assert f'<img id="{name}" src="{name}.png"' in page
        assert (tmp_path / "page" / f"{name}.png").read_bytes()[:8] == PNG
    matches = _rows(page, "matches")
    assert len(matches) == 150 + len(EPISODES)
    ids = [int(row[0]) for row in matches]
    assert ids == sorted(ids, reverse=True)  # newest first
    # the tournament's episodes, imported last, link to their replays; league games do not
    links = [row[-1] for row in matches[:len(EPISODES)]]
    expected = reversed(_episode_ids(db))
    assert links == [f'<a href="/replay/{e}">episode {e}</a>' for e in expected]
    assert {row[-1] for row in matches[len(EPISODES):]} == {"-"}
    assert "<script" not in page


def test_report_without_episodes_has_no_replay_links(league, tmp_path, capsys):
    registry, _ = league
    _run(capsys, "league", "report", "--league", registry, "--out", tmp_path, "--matches", "5")
    page = (tmp_path / "index.html").read_text()
    assert "/replay/" not in page and len(_rows(page, "matches")) == 5
    assert "The latest 5 of 154 matches" in page


def test_every_name_is_escaped(tmp_path, capsys):
    from league.registry import Match, Registry

    evil = "<img src=x onerror=alert(1)> & \"'"
    with Registry(tmp_path / "league.sqlite") as reg:
        reg.add_member(evil, "frozen", kind="permanent")
        reg.add_member("scripted", "scripted", kind="permanent")
        reg.record_match(Match("m0", "scripted", evil, "a", "dribble"))
    _run(capsys, "league", "report", "--league", tmp_path / "league.sqlite", "--out", tmp_path)
    page = (tmp_path / "index.html").read_text()
    assert evil not in page and "<img src=x" not in page
    assert html.escape(evil, quote=True) in page
    assert [row[2] for row in _rows(page, "matches")] == [html.escape(evil, quote=True)]


def test_an_empty_league_has_a_page(tmp_path, capsys):
    from league.registry import Registry

    Registry(tmp_path / "league.sqlite").close()
    _run(capsys, "league", "report", "--league", tmp_path / "league.sqlite", "--out", tmp_path)
    page = (tmp_path / "index.html").read_text()
    assert "No members yet" in page and "No matches yet" in page
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "league.sqlite"]


# -- the server -------------------------------------------------------------------------------
def _serve(registry: Path, home: Path, port: int, *extra: object) -> subprocess.Popen:
    return start(["league", "serve", "--league", str(registry), "--port", str(port),
                  *map(str, extra)], home)


def _end(process: subprocess.Popen, sig: int = signal.SIGTERM) -> str:
    """Stop the server with ``sig``; its output."""
    if process.poll() is None:
        os.kill(process.pid, sig)
    out, _ = process.communicate(timeout=60)
    return out


@pytest.fixture(scope="module")
def served(league, tmp_path_factory):
    """``league serve`` of the test league, with its episodes, on a free port: the port."""
    registry, db = league
    port = free_port()
    process = _serve(registry, tmp_path_factory.mktemp("home"), port, "--db", db, "--matches",
                     SHOWN, "--viewer-port", free_port())
    try:
        wait_for_port(port, process)
        yield port
    finally:
        _end(process)


def test_serves_the_page_and_its_figures(served):
    status, headers, index = http_get(served, "/")
    assert status == 200 and headers["content-type"].startswith("text/html")
    assert "default-src 'none'" in headers["content-security-policy"]
    assert http_get(served, "/index.html")[2] == index
    assert b'<table id="members">' in index and index.count(b"/replay/") == SHOWN // 2
    for name in ("ratings", "payoff", "nash"):
        status, headers, png = http_get(served, f"/{name}.png")
        assert (status, headers["content-type"], png[:8]) == (200, "image/png", PNG)
    with urllib.request.urlopen(f"http://127.0.0.1:{served}/?from=urllib", timeout=30) as r:
        assert r.read() == index


OUTSIDE = ["/../pyproject.toml", "/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
           "//etc/passwd", "/..%2f..%2fetc%2fpasswd", "/%2F..%2F", "/%2F..%2Fpyproject.toml",
           "/%252e%252e/pyproject.toml", "/..\\..\\pyproject.toml", "/\\etc\\passwd",
           "/index.html%00", "/index.html\x00.png", "/%69ndex.html", "/./index.html",
           "/index.html/", "/INDEX.HTML", "/etc/passwd", "/proc/self/environ", "/tests",
           "/league.sqlite", "/episodes.sqlite", "/replay/999999", "/replay/0",
           "/replay/../index.html", "/replay/1/../../pyproject.toml", "/replay/%31",
           "/payoff.png/../../pyproject.toml", "http://127.0.0.1/etc/passwd", "*"]


@pytest.mark.parametrize("path", OUTSIDE)
def test_any_other_path_is_404(served, path):
    status, _, body = http_get(served, path)
    assert status == 404, (path, body[:200])
    assert b"root:" not in body and b"[project]" not in body


def test_it_listens_on_loopback_only(served):
    bound = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for row in Path(table).read_text().splitlines()[1:]:
            local, state = row.split()[1], row.split()[3]
            address, port = local.rsplit(":", 1)
            if state == "0A" and int(port, 16) == served:
                bound.add((table, address))
    assert bound == {("/proc/net/tcp", "0100007F")}  # 127.0.0.1, and no IPv6 socket
    for address in _other_addresses():
        with pytest.raises(OSError), socket.create_connection((address, served), timeout=5):
            pass


def _other_addresses() -> list[str]:
    """This machine's IPv4 addresses other than loopback (may be none)."""
    try:
        found = socket.gethostbyname_ex(socket.gethostname())[2]
    except OSError:
        found = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:  # the address a packet out would leave from; nothing is sent
            s.connect(("192.0.2.1", 9))
            found.append(s.getsockname()[0])
        except OSError:
            pass
    return sorted({a for a in found if not a.startswith("127.")})


def test_a_port_in_use_is_one_line(league, tmp_path):
    registry, _ = league
    with socket.socket() as holder:
        holder.bind(("127.0.0.1", 0))
        holder.listen()
        port = holder.getsockname()[1]
        process = _serve(registry, tmp_path, port)
        out = process.communicate(timeout=120)[0]
    assert process.returncode == 2, out
    assert out.strip().splitlines() == [f"soccer-marl: error: port {port} on 127.0.0.1 is in use "
                                        f"(another server listens there); choose another with "
                                        f"--port"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_killed_it_leaves_nothing_behind(league, tmp_path, sig):
    registry, _ = league
    port = free_port()
    process = _serve(registry, tmp_path, port)
    wait_for_port(port, process)
    assert http_get(port, "/")[0] == 200
    assert "serving the league page" in _end(process, sig)
    assert process.returncode == 130  # the command line's "interrupted"
    assert not listening(port)
    assert _group(process.pid) == []  # no process of its group is left


def _group(pgid: int) -> list[int]:
    """The processes in process group ``pgid``."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid:
            found.append(int(stat.parent.name))
    return found


def test_bad_options_are_one_line(league, cli_error):
    registry, db = league
    serve = ["league", "serve", "--league", str(registry)]
    cli_error([*serve, "--port", "70000"], "--port", "at most 65535")
    cli_error([*serve, "--db", str(db), "--port", "8123", "--viewer-port", "8123"],
              "--viewer-port 8123 is the page's --port")
    cli_error([*serve, "--host", "192.0.2.1", "--port", str(free_port())],
              "cannot listen on 192.0.2.1")
    cli_error([*serve, "--db", str(db), "--host", "192.0.2.1", "--port", str(free_port())],
              "the replay viewer listens on 127.0.0.1 or on every interface")


def test_a_host_open_to_the_network_is_warned_of():
    from league.serve import network_warning

    for host in ("127.0.0.1", "127.0.0.2", "localhost", "::1"):
        assert network_warning(host) is None
    for host in ("0.0.0.0", "::", "192.168.1.10", "example.org"):
        line = network_warning(host)
        assert line and "\n" not in line and "without authentication" in line


# -- replays (a stand-in viewer: replay --web's command line is checked, not run) -----------
class _NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args, **kwargs):
        return None


def _open(url: str) -> tuple[int, str, str]:
    """GET ``url`` without following a redirect: status, Location, body."""
    opener = urllib.request.build_opener(_NoRedirect)
    try:
        with opener.open(url, timeout=60) as r:
            return r.status, r.headers.get("Location", ""), r.read().decode()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.headers.get("Location", ""), exc.read().decode()


def test_a_replay_starts_the_viewer_and_redirects_to_it(league, tmp_path, monkeypatch):
    from league import serve
    from league.config import load_league_config
    from league.report import write_report

    registry, db = league
    assert serve.replay_command(db, 7, "127.0.0.1", 8080) == [
        sys.executable, "-m", "soccer_marl.cli", "replay", "--db", str(db), "--episode", "7",
        "--web", "--port", "8080", "--host", "127.0.0.1"]
    commands: list[tuple[int, str, int]] = []

    def stand_in(db_path, episode, host, port):  # a server on the viewer's port until stopped
        commands.append((episode, host, port))
        if episode == ids[-1]:
            return [sys.executable, "-c", "import sys; sys.exit('soccer-marl: error: boom')"]
        return [sys.executable, "-m", "http.server", str(port), "--bind", host]

    monkeypatch.setattr(serve, "replay_command", stand_in)
    report = write_report(registry, load_league_config(), tmp_path / "page", db)
    ids = _episode_ids(db)
    port, viewer = free_port(), free_port()
    server = serve.LeagueServer("127.0.0.1", port)
    launcher = serve.ReplayLauncher(db, "127.0.0.1", viewer, timeout=60)
    server.open(serve.served_files(report), launcher, frozenset(report.episodes.values()))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        page = f"http://127.0.0.1:{port}"
        assert _open(f"{page}/replay/{ids[0]}")[:2] == (303, f"http://127.0.0.1:{viewer}/")
        first = launcher.process
        assert first is not None and listening(viewer)
        assert _open(f"{page}/replay/{ids[1]}")[:2] == (303, f"http://127.0.0.1:{viewer}/")
        assert first.poll() is not None and launcher.process is not first  # one at a time
        second = launcher.process
        status, _, body = _open(f"{page}/replay/{ids[-1]}")
        assert status == 500 and "ended (exit 1): soccer-marl: error: boom" in body
        assert second.poll() is not None
        assert _open(f"{page}/replay/999999")[0] == 404
        assert commands == [(ids[0], "127.0.0.1", viewer), (ids[1], "127.0.0.1", viewer),
                            (ids[-1], "127.0.0.1", viewer)]
        assert _open(f"{page}/replay/{ids[0]}")[0] == 303
        third = launcher.process
    finally:
        server.shutdown()
        server.server_close()
    assert third.poll() is not None and not listening(viewer) and not listening(port)
    with pytest.raises(serve.ReplayError, match="stopping"):
        launcher.start(ids[0])  # closed: no viewer starts after the server stopped


# -- in a browser -----------------------------------------------------------------------------
def screenshot_page(url: str, home: Path) -> tuple[bytes, dict[str, int]]:
    """Open the league page in headless Chromium: its full-page screenshot, the members table's
    rows and the heat map's natural width once loaded."""
    with browser_page(home) as page:
        page.set_viewport_size({"width": 1200, "height": 800})
        page.goto(url, wait_until="load")
        page.locator("table#members").wait_for()
        seen = {"members": page.locator("table#members tbody tr").count(),
                "matches": page.locator("table#matches tbody tr").count(),
                "heat_map_width": page.locator("img#payoff").evaluate(
                    "img => img.complete ? img.naturalWidth : 0"),
                "errors": sum("Content Security Policy" in line for line in page.console_lines)}
        return page.screenshot(full_page=True), seen


def test_the_page_in_a_browser(served, tmp_path):
    shot, seen = screenshot_page(f"http://127.0.0.1:{served}/", tmp_path)
    (tmp_path / "league_page.png").write_bytes(shot)
    assert (seen["members"], seen["matches"], seen["errors"]) == (len(SKILL), SHOWN, 0)
    assert seen["heat_map_width"] > 0
    shares = colour_shares(image(shot))
    assert shares["red"] > 0.002 and shares["blue"] > 0.002, shares  # the heat map's colours


def record() -> Path:
    """Serve the test league and write its screenshot to :data:`SCREENSHOT`."""
    with tempfile.TemporaryDirectory() as tmp:
        make_league(Path(tmp))
        port, cwd = free_port(), os.getcwd()
        os.chdir(tmp)  # the page names the registry as the command was given it
        try:
            process = _serve(Path("league.sqlite"), Path(tmp), port, "--db", "episodes.sqlite",
                             "--matches", SHOWN)
        finally:
            os.chdir(cwd)
        try:
            wait_for_port(port, process)
            shot, seen = screenshot_page(f"http://127.0.0.1:{port}/", Path(tmp))
        finally:
            _end(process)
    assert seen["heat_map_width"] > 0, seen
    SCREENSHOT.write_bytes(shot)
    return SCREENSHOT


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--record", action="store_true",
                        help=f"write the page's screenshot to {SCREENSHOT.relative_to(REPO)}")
    if parser.parse_args().record:
        print(f"wrote {record()}")
    else:
        sys.exit(pytest.main([__file__, "-q"]))
