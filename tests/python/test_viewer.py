"""The browser viewer (millipede.viewer): served on loopback, opened in headless Chromium
(Debian's chromium, installed by scripts/setup.sh), the millipede found in a screenshot
where its nodes project through the viewer's camera, and not found in a world without it.
Also: the controls (pause, step, speed), playback of a recording, and bad arguments."""

from __future__ import annotations

import base64
import colorsys
import glob
import io
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import numpy as np
import pytest

import millipede as mp
from millipede import viewer

WIDTH, HEIGHT = 960, 640


# ---------------------------------------------------------------------------------------
# headless Chromium through the DevTools protocol


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _read(path: str) -> str:
    with open(path) as f:
        return f.read()


class _Browser:
    """A headless Chromium with one page, driven over the DevTools protocol: real-time
    rendering (WebGL in SwiftShader), so a screenshot can be retaken until the page is
    drawn instead of guessing a fixed delay."""

    def __init__(self, exe: str) -> None:
        from websockets.sync.client import connect

        self.profile = tempfile.mkdtemp(prefix="mp-chromium-")
        self.proc = subprocess.Popen(
            [
                exe,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--use-gl=swiftshader",
                "--enable-unsafe-swiftshader",
                "--remote-debugging-port=0",
                f"--user-data-dir={self.profile}",
                f"--window-size={WIDTH},{HEIGHT}",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-extensions",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.monotonic() + 30
        while not (os.path.exists(port_file) and _read(port_file).count("\n") >= 1):
            if time.monotonic() > deadline or self.proc.poll() is not None:
                self.close()
                raise RuntimeError("chromium did not start its DevTools endpoint")
            time.sleep(0.05)
        port = int(_read(port_file).split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
            pages = json.load(r)
        page = next(p for p in pages if p["type"] == "page")
        self.ws = connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=10)
        self._id = 0
        self.events: list[dict] = []
        self.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT, deviceScaleFactor=1, mobile=False)
        self.call("Network.enable")

    def call(self, method: str, **params):
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv(timeout=30))
            if "method" in msg:
                self.events.append(msg)
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def open(self, url: str) -> None:
        self.events.clear()
        self.call("Page.navigate", url=url)

    def requested(self) -> list[str]:
        """The addresses the page has asked for since open(): documents, scripts, images,
        fetches, websockets (not those of its workers: viser's websocket lives in one, made
        from a blob: of the page)."""
        urls = []
        for e in self.events:
            if e["method"] == "Network.requestWillBeSent":
                urls.append(e["params"]["request"]["url"])
            elif e["method"] == "Network.webSocketCreated":
                urls.append(e["params"]["url"])
        return urls

    def screenshot(self) -> np.ndarray:
        from PIL import Image

        data = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def close(self) -> None:
        try:
            self.ws.close()
        except Exception:  # noqa: BLE001
            pass
        self.proc.kill()
        self.proc.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium; scripts/setup.sh installs it)")
    b = _Browser(exe)
    yield b
    b.close()


# ---------------------------------------------------------------------------------------
# what counts as the creature in a picture


def _creature_mask(img: np.ndarray) -> np.ndarray:
    """Pixels of the body's colour family: its hue (within 12 degrees), saturated and not
    dark, as lighting shades it. The ground, obstacles, food, legs in swing, the panel's
    blue are all outside it."""
    rgb = img.astype(float) / 255.0
    mx, mn = rgb.max(axis=2), rgb.min(axis=2)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        hue = np.where(mx == r, (60.0 * (g - b) / (mx - mn)) % 360.0, -1.0)
        sat = np.where(mx > 0, (mx - mn) / mx, 0.0)
    body_hue = 360.0 * colorsys.rgb_to_hsv(*(np.array(viewer.BODY_COLOR) / 255.0))[0]
    return (np.abs(hue - body_hue) <= 12.0) & (sat >= 0.4) & (mx >= 0.3) & (mx > mn)


def _overlays(h: int, w: int) -> np.ndarray:
    """The page's overlays, not the 3D canvas: the notification at the top left (headless
    Chromium renders WebGL in software, and the client says so, with an orange bar), the
    control panel at the top right and the axes at the bottom left."""
    m = np.zeros((h, w), dtype=bool)
    m[:170, :340] = True
    m[: int(0.92 * h), w - 350 :] = True
    m[h - 80 :, :80] = True
    return m


def _node_hits(img: np.ndarray, px: np.ndarray, r: int = 3) -> np.ndarray:
    """For each projected node, whether a creature pixel lies within r pixels of it."""
    mask = _creature_mask(img)
    h, w = mask.shape
    hits = []
    for x, y in px:
        xi, yi = int(round(x)), int(round(y))
        win = mask[max(0, yi - r) : yi + r + 1, max(0, xi - r) : xi + r + 1]
        hits.append(0 <= xi < w and 0 <= yi < h and bool(win.any()))
    return np.array(hits)


def _save(img: np.ndarray, name: str) -> str:
    """Keeps a screenshot for a person to look at (MILLIPEDE_TEST_OUT, else the temp dir)."""
    from PIL import Image

    out = os.environ.get("MILLIPEDE_TEST_OUT", tempfile.gettempdir())
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name)
    Image.fromarray(img).save(path)
    return path


def _wait_for(browser: _Browser, ready, timeout: float = 90.0) -> np.ndarray:
    """Screenshots until ready(img) or the timeout; returns the last one."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            img = browser.screenshot()
        except RuntimeError:  # between two documents right after a navigation: again
            if time.monotonic() > deadline:
                raise
            time.sleep(0.3)
            continue
        if ready(img) or time.monotonic() > deadline:
            return img
        time.sleep(0.5)


def _ground_drawn(img: np.ndarray) -> bool:
    """The 3D scene has arrived: the ground plane covers the lower half (before, the
    canvas is blank white)."""
    lower = img[HEIGHT // 2 :, : WIDTH - 350].astype(int)
    ground = (np.abs(lower - np.array(viewer.GROUND_COLOR)).max(axis=2) < 40) & (lower.min(axis=2) < 245)
    return ground.mean() > 0.3


def _food_drawn(img: np.ndarray) -> bool:
    """The food is drawn (green, saturated); the viewer adds it last, after the ground,
    the obstacles and the millipedes, so once it shows the whole scene has arrived."""
    rgb = img.astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    green = (g > r + 60) & (g > b + 50) & ~_overlays(*img.shape[:2])
    return int(green.sum()) >= 20


def _scene_drawn(img: np.ndarray) -> bool:
    return _ground_drawn(img) and _food_drawn(img)


# ---------------------------------------------------------------------------------------
# the browser tests


def _env() -> dict:
    env = dict(os.environ)
    pkg_root = os.path.dirname(os.path.dirname(os.path.abspath(mp.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([pkg_root, env.get("PYTHONPATH", "")])
    return env


def _start_cli(command: list[str]) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    deadline = time.monotonic() + 30
    for line in proc.stdout:
        if line.startswith("millipede viewer: "):
            return proc, line.split()[2]
        if time.monotonic() > deadline:
            break
    proc.kill()
    _, err = proc.communicate(timeout=15)
    raise AssertionError(f"the viewer did not start: {err}")


def _view_command() -> tuple[list[str], object]:
    """The command that serves a world paused at t = 0, and a function that builds the same
    world: `millipede view SCENARIO --paused` once the CLI has it and a scenario ships, else
    this module's own entry on its demo world."""
    with socket.socket() as sock:  # a free port (the viewer takes the next one if it went meanwhile)
        sock.bind(("127.0.0.1", 0))
        port = str(sock.getsockname()[1])
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    scenarios = sorted(
        glob.glob(os.path.join(root, "examples", "scenarios", "*.toml")),
        key=lambda p: os.path.basename(p) != "walk.toml",
    )  # the walk first
    if hasattr(mp, "load_scenario") and scenarios:
        h = subprocess.run(
            [sys.executable, "-m", "millipede", "view", "--help"],
            capture_output=True,
            text=True,
            env=_env(),
            timeout=60,
        )
        if h.returncode == 0 and "--paused" in h.stdout:
            return (
                [sys.executable, "-m", "millipede", "view", scenarios[0], "--paused", "--port", port],
                lambda: mp.load_scenario(scenarios[0]),
            )
    return [sys.executable, "-m", "millipede.viewer", "--demo", "--paused", "--port", port], viewer.demo_world


def test_millipede_drawn_in_chromium(browser):
    """`millipede view` (or `python -m millipede.viewer --demo`) paused on loopback: in the
    screenshot, pixels of the body's colour where each node projects through the viewer's
    camera."""
    command, build = _view_command()
    proc, url = _start_cli(command)
    try:
        assert url.startswith("http://127.0.0.1:")
        world = build()  # the same world (deterministic), at t = 0 as served paused
        px = viewer.default_camera(world).project(np.asarray(world.millipedes[0].positions), WIDTH, HEIGHT)
        assert not _overlays(HEIGHT, WIDTH)[px[:, 1].astype(int), px[:, 0].astype(int)].any(), (
            "the camera puts the body under the page's overlays"
        )
        browser.open(url)
        img = _wait_for(browser, lambda im: _ground_drawn(im) and _node_hits(im, px).mean() >= 0.9)
        path = _save(img, "viewer_millipede.png")
        # offline: the page asks nothing of any server but the viewer (its client is in the wheel)
        host = url.split("//")[1].rstrip("/")
        foreign = [
            u
            for u in browser.requested()
            if not u.startswith(("data:", "blob:")) and u.split("//")[1].split("/")[0] != host
        ]
        assert not foreign, f"the page asked other servers for {foreign}"
        assert url in browser.requested(), browser.requested()  # the events were seen
        hits = _node_hits(img, px)
        assert hits.mean() >= 0.9, f"creature pixels at {hits.sum()} of {len(hits)} nodes ({path})"
        # and not everywhere: the body covers a small part of the canvas
        mask = _creature_mask(img) & ~_overlays(HEIGHT, WIDTH)
        assert 0.001 < mask.mean() < 0.1, f"creature pixels cover {mask.mean():.3%} of the canvas ({path})"
        # and they are the creature's: near its nodes or legs (points along each leg), not elsewhere
        hips, feet = world.millipedes[0].leg_geometry()
        f = np.linspace(0.0, 1.0, 6)[:, None, None, None]
        legs = (hips[None] + f * (feet - hips)[None]).reshape(-1, 3)
        ref = viewer.default_camera(world).project(
            np.concatenate([np.asarray(world.millipedes[0].positions), legs]), WIDTH, HEIGHT
        )
        ys, xs = np.nonzero(mask)
        far = np.hypot(xs[:, None] - ref[None, :, 0], ys[:, None] - ref[None, :, 1]).min(axis=1) > 20
        assert far.mean() < 0.02, f"{far.sum()} creature pixels far from its nodes and legs ({path})"
    finally:
        proc.terminate()
        proc.communicate(timeout=15)


def test_no_millipede_no_creature_pixels(browser):
    """The same scene and camera without the millipede: the scene is drawn (the ground is
    there) and not one pixel of the body's colour on the canvas, at the nodes or anywhere."""
    with_it = viewer.demo_world()
    camera = viewer.default_camera(with_it)
    px = camera.project(np.asarray(with_it.millipedes[0].positions), WIDTH, HEIGHT)
    v = viewer.serve(viewer.demo_world(millipede=False), port=0, block=False, paused=True, camera=camera)
    try:
        browser.open(v.url)
        img = _wait_for(browser, _scene_drawn)
        path = _save(img, "viewer_empty.png")
        assert _scene_drawn(img), f"the scene was not drawn ({path})"
        assert not _node_hits(img, px).any(), f"creature pixels where the nodes would be ({path})"
        n = int((_creature_mask(img) & ~_overlays(HEIGHT, WIDTH)).sum())
        assert n == 0, f"{n} creature pixels in a world without a millipede ({path})"
    finally:
        v.stop()


_PANEL_JS = """(() => {
  const shown = el => { const r = el.getBoundingClientRect(); return r.width > 0 && r.height > 0
    && r.top < innerHeight && r.left < innerWidth && getComputedStyle(el).visibility !== 'hidden'; };
  const texts = sel => [...document.querySelectorAll(sel)].filter(shown).map(e => e.innerText.trim());
  return {buttons: texts('button'), labels: texts('label'), text: document.body.innerText};
})()"""


def _panel(browser: _Browser) -> dict:
    """The buttons and labels shown in the page (laid out, on screen), and its text."""
    return browser.call("Runtime.evaluate", expression=_PANEL_JS, returnByValue=True)["result"]["value"]


def _panel_ready(p: dict) -> bool:
    return (
        any(b in ("Pause", "Resume") for b in p["buttons"])
        and "Step" in p["buttons"]
        and any(lab.startswith("Speed") for lab in p["labels"])
        and "Brain mode" in p["labels"]
        and "Time [s]" in p["labels"]
        and "Follow the millipede" in p["labels"]
    )


def test_forage_followed_after_20_s_with_the_panel_shown(browser):
    """`millipede view forage` (its world, served as the CLI serves it) run 20 simulated
    seconds before a browser opens it: the browser's camera looks where the viewer follows
    (the first millipede's centroid plus the initial offset), the creature's pixels are where
    its nodes project through that camera, and the page shows the library's panel (pause,
    step, speed, time, brain mode, follow), not viser's settings pane. Then 5 s more with the
    browser open: still followed."""
    world = mp.load_scenario("forage")
    v = viewer.serve(world, port=0, block=False, paused=True)
    try:
        steps = int(round(20.0 / world.params.dt))
        v.step(steps)
        assert world.time == pytest.approx(20.0)
        orbit = v.camera.position - v.camera.look_at
        for extra, name in ((0, "viewer_follow_20s.png"), (int(round(5.0 / world.params.dt)), "viewer_follow_25s.png")):
            if extra:
                v.step(extra)
            else:
                browser.open(v.url)
            target = v.follow_target()
            head = np.asarray(world.millipedes[0].positions)[0]
            assert np.linalg.norm(target[:2] - head[:2]) < 0.3  # the creature has walked: a moving target
            cam = viewer.Camera(position=target + orbit, look_at=target, up=v.camera.up, fov=v.camera.fov)
            px = cam.project(np.asarray(world.millipedes[0].positions), WIDTH, HEIGHT)
            on_canvas = (px[:, 0] >= 0) & (px[:, 0] < WIDTH) & (px[:, 1] >= 0) & (px[:, 1] < HEIGHT)
            assert on_canvas.all(), "the followed camera does not frame the body"
            deadline = time.monotonic() + 90
            while True:  # the server's state: the browser reported the camera it was sent
                cams = [c.camera for c in v.server.get_clients().values()]
                ok = [c for c in cams if np.linalg.norm(np.asarray(c.look_at) - target) < 1e-3]
                if ok or time.monotonic() > deadline:
                    break
                time.sleep(0.2)
            assert ok, f"no browser looks at the millipede {target}: {[np.asarray(c.look_at) for c in cams]}"
            img = _wait_for(browser, lambda im, px=px: _ground_drawn(im) and _node_hits(im, px).mean() >= 0.9)
            path = _save(img, name)
            hits = _node_hits(img, px)
            assert hits.mean() >= 0.9, (
                f"creature pixels at {hits.sum()} of {len(hits)} nodes at t = {world.time} s ({path})"
            )
        deadline = time.monotonic() + 60
        while not _panel_ready(p := _panel(browser)) and time.monotonic() < deadline:
            time.sleep(0.5)
        assert _panel_ready(p), f"the panel's controls are not in the page: {p['buttons']}, {p['labels']}"
        assert "Dev Settings" not in p["text"], "viser's settings pane is shown instead of the panel"
        assert "t = 25.000 s" in p["text"], p["text"]
        mode = world.millipedes[0].brain_mode
        assert v._mode_text.value == mode and f"millipede 0: {mode}" in p["text"], p["text"]
    finally:
        v.stop()


def test_initial_camera_follows_for_new_browsers():
    """Without a browser: the camera a new browser (and "Reset View") takes moves with the
    millipede, keeping the initial camera's orbit; following off, it stays."""
    world = mp.load_scenario("forage")
    v = _serve(world)
    try:
        orbit = v.camera.position - v.camera.look_at
        v.step(2500)
        target = v.follow_target()
        assert np.linalg.norm(target - v.camera.look_at) > 0.02  # it walked
        deadline = time.monotonic() + 30
        while np.linalg.norm(v.server.initial_camera.look_at - target) > 1e-9 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert np.allclose(v.server.initial_camera.look_at, target, atol=1e-9)
        assert np.allclose(v.server.initial_camera.position, target + orbit, atol=1e-9)
        v._follow.value = False
        v.step(2500)
        time.sleep(1.5)
        assert np.allclose(v.server.initial_camera.look_at, target, atol=1e-9)
    finally:
        v.stop()


# ---------------------------------------------------------------------------------------
# the viewer without a browser: controls, playback, arguments


def _serve(world, **kw):
    kw.setdefault("paused", True)
    return viewer.serve(world, port=0, host="127.0.0.1", block=False, **kw)


def test_pause_step_resume_and_bitwise_stepping():
    """Paused, the world stands; step(n) advances exactly n physics steps (in chunks that
    give bitwise the trajectory of stepping directly); resume lets time run."""
    world = viewer.demo_world()
    v = _serve(world)
    try:
        assert v.url.startswith("http://127.0.0.1:") and v.port > 0
        v.step(7)
        v.step(5)
        assert world.step_count == 12
        assert v.time == world.time  # the frame shown is the world's
        ref = viewer.demo_world()
        ref.step(12)
        assert np.array_equal(np.asarray(world.millipedes[0].positions), np.asarray(ref.millipedes[0].positions))
        assert world.get_state() == ref.get_state()
        v.resume()
        deadline = time.monotonic() + 30
        while world.step_count == 12 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert world.step_count > 12, "resumed, the world did not advance"
        v.pause()
        v.step(1)  # done in an iteration that saw the pause
        c = world.step_count
        v.step(1)
        assert world.step_count == c + 1
        assert v.paused
        v.speed = 2.5
        assert v.speed == 2.5
        v.speed = 20.0  # past the slider's end: the slider grows
        assert v.speed == 20.0 and v._speed_slider.max >= 20.0
        with pytest.raises(ValueError, match="speed"):
            v.speed = 0.0
        with pytest.raises(ValueError, match="n must be >= 1"):
            v.step(0)
    finally:
        v.stop()
    v.stop()  # twice: a no-op
    with pytest.raises(RuntimeError, match="stopped"):
        v.step(1)


def test_a_diverging_world_pauses_with_the_error_shown():
    """A SimulationError in the stepping thread pauses the viewer and shows in its panel;
    the server keeps serving and the world keeps its last finite state."""
    world = mp.World()
    m = world.add_millipede()
    m.set_velocities(np.full((m.segments, 3), 2e3))  # past WorldParams.max_speed in one step
    v = _serve(world, paused=False)
    try:
        deadline = time.monotonic() + 30
        while not v.error and time.monotonic() < deadline:
            time.sleep(0.05)
        assert v.error.startswith("SimulationError") and v.paused
        assert world.step_count == 0
        deadline = time.monotonic() + 30
        while "stopped by an error" not in v._status.content and time.monotonic() < deadline:
            time.sleep(0.05)
        assert "SimulationError" in v._status.content
    finally:
        v.stop()


def test_playback_of_a_recorder_and_of_an_npz(tmp_path):
    """A Recorder plays back sample by sample: the frame's nodes are the recorded ones, the
    hips rebuilt from them are the model's, the feet within a millimetre; the same from an
    .npz with the same-named arrays, with brain modes as names."""
    world = viewer.demo_world()
    rec = world.add_recorder(0, every=25, seconds=2.0)
    world.step(500)
    m = world.millipedes[0]
    pb = viewer.Playback(rec, world=world)
    assert len(pb) == rec.samples and pb.millipedes == 1
    last = pb.frame(len(pb) - 1)
    assert np.array_equal(last.creatures[0].positions, np.asarray(rec.positions)[-1])
    hips, feet = m.leg_geometry()
    assert np.allclose(last.creatures[0].hips, hips, atol=1e-12)
    assert np.abs(last.creatures[0].feet - feet).max() < 1e-3
    assert np.array_equal(last.creatures[0].stance, np.asarray(m.leg_stance))
    assert pb.index_at(-1.0) == 0 and pb.index_at(1e9) == len(pb) - 1
    assert pb.index_at(float(rec.times[3])) == 3

    v = _serve(world, recording=rec)
    try:
        v.step(3)
        assert v.time == float(rec.times[3])
        shown = np.asarray(v._scene.nodes[0].batched_positions)
        assert np.allclose(shown, np.asarray(rec.positions)[3].astype(np.float32))
        v.step(10_000)  # clamps at the last sample
        assert v.time == float(rec.times[-1])
    finally:
        v.stop()

    path = tmp_path / "rec.npz"
    modes = np.array(["random_walk"] * rec.samples)
    np.savez(
        path,
        times=rec.times,
        positions=rec.positions,
        headings=rec.headings,
        leg_angles=rec.leg_angles,
        leg_stance=rec.leg_stance,
        brain_mode=modes,
    )
    pb2 = viewer.Playback(str(path), world=world)
    f = pb2.frame(2)
    assert np.array_equal(f.creatures[0].positions, np.asarray(rec.positions)[2])
    assert f.creatures[0].mode == "random_walk"
    codes = {
        "times": rec.times,
        "positions": rec.positions,
        "brain_modes": np.array([-1] + [1] * (rec.samples - 1)),
        "brain_mode_names": np.array(["random_walk", "track_food", "avoid_obstacle"]),
    }
    pb3 = viewer.Playback(codes)
    assert [pb3.frame(k).creatures[0].mode for k in (0, 1)] == ["none", "track_food"]
    assert pb3.frame(1).creatures[0].hips is None  # no leg angles recorded: no legs drawn


def test_playback_of_a_recording_with_tracks_and_events():
    """A Recording-like object (tracks, one per millipede, each saying which it recorded;
    events as dicts): every track is drawn with its millipede's parameters, and food
    disappears when an 'ate' event says so."""
    from types import SimpleNamespace

    world = mp.World(mp.WorldParams(seed=2))
    world.add_millipede(mp.MillipedeParams(segments=10), position=(0.0, 0.0))
    world.add_millipede(mp.MillipedeParams(segments=6, body_width=0.012), position=(0.0, 0.15))
    world.add_food((0.3, 0.0))
    world.add_food((0.3, 0.2))
    recs = [world.add_recorder(1, every=10), world.add_recorder(0, every=10)]  # in another order
    world.step(100)
    eaten_id = world.food[0].id
    rec = SimpleNamespace(tracks=recs, events=[{"time": 0.1, "kind": "ate", "millipede": 0, "food": eaten_id}])
    pb = viewer.Playback(rec, world=world)
    assert pb.millipedes == 2
    assert [tr["params"].segments for tr in pb._tracks] == [6, 10]
    assert pb._tracks[0]["params"].body_width == 0.012
    v = _serve(world, recording=rec)
    try:
        assert len(v.frame.food) == 2  # t = 0: nothing eaten yet
        v.step(len(pb) - 1)
        assert v.time == float(recs[0].times[-1]) and v.time > 0.1
        assert len(v.frame.food) == 1 and v.frame.food[0][1] == 0.2
        assert [len(c.positions) for c in v.frame.creatures] == [6, 10]
    finally:
        v.stop()


def test_bad_arguments_name_what_is_wrong(tmp_path, monkeypatch):
    world = viewer.demo_world()
    with pytest.raises(TypeError, match="world"):
        viewer.serve("world.toml", block=False)
    with pytest.raises(ValueError, match="port"):
        viewer.serve(world, port=-1, block=False)
    with pytest.raises(TypeError, match="port"):
        viewer.serve(world, port="8080", block=False)
    with pytest.raises(ValueError, match="speed"):
        viewer.serve(world, speed=float("nan"), block=False)
    with pytest.raises(FileNotFoundError, match="nope.npz"):
        viewer.serve(world, recording=str(tmp_path / "nope.npz"), block=False)
    np.savez(tmp_path / "bad.npz", times=np.arange(3.0))
    with pytest.raises(ValueError, match="positions"):
        viewer.serve(world, recording=str(tmp_path / "bad.npz"), block=False)
    with pytest.raises(ValueError, match="times"):
        viewer.Playback({"times": np.array([0.0, 2.0, 1.0]), "positions": np.zeros((3, 4, 3))})
    with pytest.raises(ValueError, match="a world, or a recording"):
        viewer.serve(None, block=False)
    with pytest.raises(SystemExit):
        viewer.main([])
    monkeypatch.setitem(sys.modules, "viser", None)  # as if the extra were not installed
    with pytest.raises(ImportError, match=r"millipede\[viewer\]"):
        viewer.serve(world, block=False)


def test_several_millipedes_legless_brainless_and_a_height_field():
    """Every millipede is drawn (a legless one without legs, a brainless one without
    antennas), over a height field drawn as a surface; stepping draws them all."""
    world = mp.World(mp.WorldParams(seed=1))
    x = np.arange(40) * 0.02 - 0.4
    world.set_height_field(0.005 * np.sin(x[None, :] * 20) * np.cos(x[:, None] * 15), 0.02, (-0.4, -0.4))
    world.add_millipede(mp.MillipedeParams(segments=12), position=(0.0, 0.0))
    world.add_millipede(mp.MillipedeParams(segments=8, legs=False), position=(0.0, 0.1), brain=False)
    v = _serve(world)
    try:
        assert len(v._scene.nodes) == 2
        assert v._scene.legs[1] is None and v._scene.antennas[1] is None
        assert v._scene.server.scene.get_handle_by_name("/ground/terrain") is not None
        v.step(50)
        f = v.frame
        assert [len(c.positions) for c in f.creatures] == [12, 8]
        for i, _ in enumerate(f.creatures):
            shown = np.asarray(v._scene.nodes[i].batched_positions)
            assert np.allclose(shown, np.asarray(world.millipedes[i].positions).astype(np.float32))
        assert f.creatures[1].mode == "none" and f.creatures[1].hips is None
    finally:
        v.stop()


def test_camera_projection():
    """The camera's projection: its target at the canvas centre, up is up, behind is NaN."""
    world = viewer.demo_world()
    cam = viewer.default_camera(world)
    c = cam.project(cam.look_at, 800, 600)
    assert np.allclose(c, (400.0, 300.0))
    above = cam.project(cam.look_at + [0.0, 0.0, 0.01], 800, 600)
    assert above[1] < 300.0
    behind = cam.project(cam.position + (cam.position - cam.look_at), 800, 600)
    assert np.isnan(behind).all()
