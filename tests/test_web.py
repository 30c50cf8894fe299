"""Watching in a browser (``soccer-marl watch``, ``soccer-marl replay --web``), tested in a
real one: headless Chromium opens the viewer, waits for its client to paint, and the
screenshots show the field and both robots, moving; a replay's viewer ends on the stored final
state; ports in use, bad episodes and hosts are one-line errors; the default bind is loopback;
killed, nothing is left behind.

``python tests/test_web.py --record`` takes the docs' screenshots (docs/figures/watch.png,
docs/figures/replay.png) with the code of these tests."""

from __future__ import annotations

import os
import signal
import socket
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import browser  # noqa: E402

from league.db import EpisodeDB  # noqa: E402
from soccer_marl import cli  # noqa: E402

FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures"
#: A point over the scene (right of the options panel), for the keys that go to it; the
#: panel's width (pixels).
VIEW_X, VIEW_Y = 500, 250
PANEL = 260
#: Paths outside what the viewer serves.
OUTSIDE = ["/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "//etc/passwd",
           "/..%2f..%2f..%2fetc%2fpasswd", "/wasm/../../../../etc/passwd",
           "/wasm/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/etc/passwd", "/%2Fetc%2Fpasswd",
           "/wasm/..%5c..%5c..%5cetc%5cpasswd"]


def _tournament(folder: Path) -> Path:
    """Two short stored episodes of the scripted dribbler against the pursuer (ids 1, 2)."""
    db = folder / "episodes.sqlite"
    assert cli.main(["tournament", "scripted", "pursuer", "--episodes", "2", "--max-steps",
                     "40", "--db", str(db), "--workers", "1", "--no-progress"]) == 0
    return db


def _gone(process) -> bool:
    """Whether ``process``'s group has no process left."""
    try:
        os.killpg(process.pid, 0)
    except ProcessLookupError:
        return True
    return False


def _watched(page, port: int) -> tuple[np.ndarray, np.ndarray]:
    """Two screenshots a second apart once the viewer has painted the field."""
    page.goto(f"http://127.0.0.1:{port}/", wait_until="load")
    first = browser.rendered(page)
    page.wait_for_timeout(1000)
    return first, browser.image(page.screenshot())


def shoot_watch(folder: Path, out: Path | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``soccer-marl watch scripted pursuer`` in the browser: two screenshots (the second
    written to ``out``), after checking the bind; the process is stopped with SIGTERM and
    checked gone, its port closed."""
    port = browser.free_port()
    process = browser.start(["watch", "scripted", "pursuer", "--port", str(port)], folder)
    try:
        browser.wait_for_port(port, process)
        assert browser.bound_addresses(port) == {"127.0.0.1"}  # this machine only
        for path in OUTSIDE:
            status, _, body = browser.http_get(port, path)
            assert status == 404 and b"root:" not in body, (path, status)
        with browser.browser_page(folder) as page:
            first, second = _watched(page, port)
            if out is not None:
                page.screenshot(path=str(out))
    finally:
        process.send_signal(signal.SIGTERM)
        code = process.wait(60)
    output = process.stdout.read()
    assert code == 130 and "soccer-marl: interrupted" in output, output[-2000:]
    assert _gone(process) and not browser.listening(port)
    return first, second


def test_watch_shows_both_robots_moving_in_a_real_browser(tmp_path):
    first, second = shoot_watch(tmp_path)
    for shot in (first, second):
        shares = browser.colour_shares(shot)
        assert shares["green"] > 0.2, shares  # the field
        assert shares["red"] > 2e-4 and shares["blue"] > 2e-4, shares  # both robots
    changed = float((np.abs(first - second).max(axis=2) > 30).mean())
    assert changed > 0.002, changed  # the match plays on


def test_a_replay_in_the_browser_is_the_stored_episode(tmp_path):
    from league.replay import replay_web

    db = _tournament(tmp_path)
    with EpisodeDB(db) as episodes:
        _, stored = episodes.episode(1)
    assert stored.final_state is not None
    lines: list[str] = []
    r = replay_web(db, 1, port=browser.free_port(), speed=0, hold=0, log=lines.append)
    assert r.matches and r.streamed == stored.final_state and r.streamed_matches
    assert "ends on the stored final state" in lines[-1]


def shoot_replay(folder: Path, out: Path | None = None) -> tuple[np.ndarray, tuple]:
    """``soccer-marl replay --web`` of a stored episode in the browser, then scrubbed back
    (:func:`_scrubbed_back`); killed with SIGKILL and checked gone, its port closed."""
    db = _tournament(folder)
    port = browser.free_port()
    process = browser.start(["replay", "--db", str(db), "--episode", "2", "--web", "--port",
                             str(port)], folder)
    try:
        browser.wait_for_port(port, process)
        with browser.browser_page(folder) as page:
            shot, _ = _watched(page, port)
            if out is not None:
                page.screenshot(path=str(out))
            scrubbed = _scrubbed_back(page)
    finally:
        process.kill()
        process.wait(60)
    assert _gone(process) and not browser.listening(port)
    return shot, scrubbed


def _scrubbed_back(page) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pause (Space over the scene), two screenshots a second apart, then a second back on the
    timeline (the left arrow, 50 frames of 20 ms) and a third."""
    page.mouse.move(VIEW_X, VIEW_Y)
    page.keyboard.press("Space")
    page.wait_for_timeout(1500)
    paused = browser.image(page.screenshot())
    page.wait_for_timeout(1000)
    still = browser.image(page.screenshot())
    for _ in range(50):
        page.keyboard.press("ArrowLeft")
    page.wait_for_timeout(1500)
    return paused, still, browser.image(page.screenshot())


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    """The share of the scene's pixels that differ between two screenshots (the options panel
    at the left, whose timeline moves, and the status bar left out)."""
    h = a.shape[0] - 40
    return float((np.abs(a[:h, PANEL:] - b[:h, PANEL:]).max(axis=2) > 30).mean())


def test_a_replay_plays_in_a_real_browser_scrubs_back_and_a_kill_leaves_nothing(tmp_path):
    shot, (paused, still, back) = shoot_replay(tmp_path)
    shares = browser.colour_shares(shot)
    assert shares["green"] > 0.2 and shares["red"] > 2e-4 and shares["blue"] > 2e-4, shares
    assert _changed(paused, still) < 1e-4  # paused: nothing moves
    assert _changed(still, back) > 2e-4  # a second back on the timeline: the robots elsewhere


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_port_in_use_a_bad_episode_and_a_bad_host_are_one_line_errors(tmp_path, capsys):
    db = _tournament(tmp_path)
    capsys.readouterr()
    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        port = held.getsockname()[1]
        for argv in (["watch", "scripted", "frozen"],
                     ["replay", "--db", str(db), "--episode", "1", "--web"]):
            assert cli.main([*argv, "--port", str(port)]) == 2
            assert f"port {port} is in use" in _one_line_error(capsys)
    free = str(browser.free_port())
    assert cli.main(["replay", "--db", str(db), "--episode", "99", "--web", "--port", free]) == 2
    assert "99" in _one_line_error(capsys)
    assert cli.main(["watch", "scripted", "frozen", "--host", "10.1.2.3", "--port", free]) == 2
    assert "10.1.2.3" in _one_line_error(capsys)
    assert cli.main(["watch", "scripted", "frozen", "--port", "70000"]) == 2
    assert "at most 65535" in _one_line_error(capsys)
    assert cli.main(["replay", "--db", str(db), "--episode", "1", "--web", "--video",
                     str(tmp_path / "x.mp4")]) == 2
    assert "one at a time" in _one_line_error(capsys)


def test_every_interface_is_opened_only_when_asked_and_with_a_warning(capsys):
    from soccer_marl.envs.parallel_env import SoccerEnv
    from soccer_marl.web.studio import WebStream

    env = SoccerEnv("dribble")
    port = browser.free_port()
    with WebStream(env.world.model, host="0.0.0.0", port=port) as stream:
        assert browser.bound_addresses(port) & {"::", "0.0.0.0"}
        assert stream.url == f"http://0.0.0.0:{port}/"
    assert "open to the network" in capsys.readouterr().err
    assert not browser.listening(port)
    env.close()


def test_watch_plays_a_game_of_teams_and_keeps_the_score():
    from league.watch import watch

    lines: list[str] = []
    results = watch("scripted-player", "keeper,scripted-player", task="game", team_size=2,
                    episodes=2, max_steps=20, speed=0, hold=0, port=browser.free_port(),
                    log=lines.append)
    assert len(results) == 2 and [r.spec.a_side for r in results] == ["blue", "red"]
    assert lines[-1].startswith("episode 2: ")
    assert "score scripted-player 0 - 0 keeper,scripted-player" in lines[-1]


def _record() -> None:
    """Take the docs' screenshots."""
    import tempfile

    FIGURES.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as folder:
        shoot_watch(Path(folder), FIGURES / "watch.png")
        shoot_replay(Path(folder) / "replay", FIGURES / "replay.png")
    print(f"wrote {FIGURES / 'watch.png'} and {FIGURES / 'replay.png'}")


def test_a_path_climbing_out_of_the_served_files_is_sent_where_nothing_is_served():
    from soccer_marl.web import plugins

    for path in OUTSIDE:
        if ".." in path.split("/"):
            assert plugins._inside(path) == plugins.OUTSIDE, path
    for path in ("/", "/index.html?sid=1", "/wasm/mujoco.wasm", "/assets/a..b.png", "/model"):
        assert plugins._inside(path) == path
    assert plugins._inside("http://127.0.0.1:8080/../x") == plugins.OUTSIDE  # absolute form
    plugins.guard_paths()
    plugins.guard_paths()  # once is enough: the second call does not wrap the wrapper
    from mujoco.studio.web import web_server
    assert web_server._normalize_request_path("/a/../b") == plugins.OUTSIDE


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit("usage: python tests/test_web.py --record")
    _record()

