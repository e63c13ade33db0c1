"""The playground page in a real browser: Debian's Chromium, driven by Selenium through the
system chromedriver, against a real `gesto serve` with an API key.

For each robot it plans a validated movement from the form and checks what a user sees: the
speed plot (with the executed speed), the joint-limit bars, the arm and its hand path drawn
(pixels of each one's colour on its canvas), the warnings, tracking and legibility tables, a
hover read-out, no console errors; it downloads the JSON, CSV and (when the server has the
endpoint) ROS 2 bag, and shows two problems (a wrong key, an unreachable target, an invalid
field). One screenshot per robot goes to the test's tmp_path, and to
``$GESTO_PLAYGROUND_SCREENSHOTS`` when that is set.

Chromium missing is a failure, not a skip: `make test` installs it (`make system-deps`).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import time
from pathlib import Path

import httpx
import pytest

from tests.localserver import serve

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
KEY = "playground-test-key"
ROBOTS = ["baxter", "icub", "panda", "ur5e"]
BACKGROUND = {"speed-plot": (255, 255, 255), "usage-plot": (255, 255, 255),
              "arm-view": (251, 252, 253)}
# The page's colours (playground.js): planned, executed, the arm, the limit, the envelope.
PLANNED = (35, 100, 170)
EXECUTED = (224, 123, 57)
ARM = (57, 64, 77)
LIMIT = (179, 38, 30)
ENVELOPE = (60, 157, 93)

INK = """
const [id, colours, tolerance] = arguments;
const c = document.getElementById(id);
const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
const counts = colours.map(() => 0);
for (let i = 0; i < d.length; i += 4) {
  colours.forEach((k, j) => {
    if (Math.abs(d[i] - k[0]) <= tolerance && Math.abs(d[i + 1] - k[1]) <= tolerance
        && Math.abs(d[i + 2] - k[2]) <= tolerance) counts[j] += 1;
  });
}
return counts;
"""


def _require_browser():
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not Path(p).exists()]
    if missing:
        pytest.fail(f"{' and '.join(missing)} missing: the playground test needs Debian's "
                    "chromium and chromium-driver (`make system-deps`, or `apt-get install "
                    "chromium chromium-driver`)", pytrace=False)
    try:
        import selenium  # noqa: F401
    except ImportError:
        pytest.fail("selenium is missing: `.venv/bin/pip install -e '.[dev]'`", pytrace=False)


@pytest.fixture(scope="module")
def server(model_path, tmp_path_factory):
    _require_browser()
    log = tmp_path_factory.mktemp("playground") / "server.log"
    with serve(model_path, env={"GESTO_API_KEYS": KEY}, log=log) as (url, _):
        yield url


@pytest.fixture(scope="module")
def downloads(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="module")
def browser(server, downloads):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                     "--disable-gpu", "--window-size=1400,1900", "--force-device-scale-factor=1"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    options.add_experimental_option("prefs", {
        "download.default_directory": str(downloads), "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(downloads)})
    driver.set_script_timeout(10)
    try:
        yield driver
    finally:
        driver.quit()


def _wait(driver, condition, timeout=30.0, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}; page status: "
                         f"{driver.find_element('id', 'status').text!r}, problem: "
                         f"{driver.find_element('id', 'problem').text!r}")


def _status(driver) -> str:
    return driver.find_element("id", "status").get_attribute("data-state")


def _submit(driver, expect: str, timeout: float = 30.0):
    driver.execute_script("document.getElementById('status').dataset.state = 'sent'")
    driver.find_element("id", "plan").click()
    _wait(driver, lambda: _status(driver) in ("done", "error", "ready", "auth"), timeout,
          f"the page to answer ({expect})")
    assert _status(driver) == expect, (
        f"expected {expect}, got {_status(driver)}: {driver.find_element('id', 'problem').text}")


def _severe(driver) -> list[str]:
    return [entry["message"] for entry in driver.get_log("browser")
            if entry["level"] == "SEVERE"]


def _set(driver, element_id: str, value):
    """Set a form control's value the way a user's edit does (input and change events)."""
    driver.execute_script("""
        const el = document.getElementById(arguments[0]);
        if (el.type === 'checkbox' || el.type === 'radio') el.checked = arguments[1];
        else el.value = arguments[1];
        el.dispatchEvent(new Event('input', {bubbles: true}));
        el.dispatchEvent(new Event('change', {bubbles: true}));""", element_id, value)


def _choose(driver, name: str, value: str):
    driver.find_element("css selector", f"input[name={name}][value={value}]").click()


def _problem(driver) -> dict:
    return {
        "shown": driver.find_element("id", "problem").is_displayed(),
        "title": driver.find_element("id", "problem-title").text,
        "detail": driver.find_element("id", "problem-detail").text,
        "errors": driver.find_element("id", "problem-errors").text,
    }


def _download(downloads: Path, suffix: str, timeout: float = 15.0) -> Path:
    def found():
        files = [p for p in downloads.glob(f"*{suffix}") if p.stat().st_size > 0]
        return files[0] if files else None

    path = _wait_file(found, timeout, suffix)
    final = downloads / "done" / path.name
    final.parent.mkdir(exist_ok=True)
    return Path(shutil.move(path, final))


def _wait_file(found, timeout, suffix):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        path = found()
        if path is not None and not list(path.parent.glob("*.crdownload")):
            return path
        time.sleep(0.05)
    raise AssertionError(f"no {suffix} file downloaded")


def _screenshot(driver, tmp_path: Path, name: str):
    path = tmp_path / f"playground-{name}.png"
    driver.save_screenshot(str(path))
    extra = os.environ.get("GESTO_PLAYGROUND_SCREENSHOTS")
    if extra:
        Path(extra).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(extra) / path.name)
    return path


def _has_bag_route(url: str) -> bool:
    """Whether the server offers ROS 2 bags (its spec lists the route): the bag download is
    tested once it does."""
    paths = httpx.get(f"{url}/openapi.json", timeout=10).json()["paths"]
    return any(path.startswith("/v1/trajectories/bag") for path in paths)


def test_playground_in_a_real_browser(server, browser, downloads, tmp_path):
    driver = browser

    # The page is open; what it computes needs the key, like the rest of /v1.
    assert httpx.get(f"{server}/playground", timeout=10).status_code == 200
    assert httpx.post(f"{server}/v1/playground/frames", timeout=10,
                      json={"robot": "panda", "positions": [[0.0] * 7]}).status_code == 401

    # / leads to the page; the server wants a key, so the page asks for one.
    driver.get(f"{server}/")
    assert driver.current_url.endswith("/playground")
    _wait(driver, lambda: _status(driver) == "auth", 15, "the page to ask for a key")
    assert driver.find_element("id", "auth").is_displayed()

    # A wrong key: the 401 problem is shown.
    driver.find_element("id", "api-key").send_keys("wrong")
    _submit(driver, "error")
    problem = _problem(driver)
    assert problem["shown"] and problem["title"] == "Unauthorized", problem
    assert "API key" in problem["detail"], problem
    driver.get_log("browser")  # the 401 is logged by the browser: not counted below

    key = driver.find_element("id", "api-key")
    key.clear()
    key.send_keys(KEY)
    _submit(driver, "ready")
    options = [o.get_attribute("value")
               for o in driver.find_elements("css selector", "#robot option")]
    assert options == ROBOTS
    assert not driver.find_element("id", "problem").is_displayed()
    modes = [o.get_attribute("value") for o in driver.find_elements("css selector", "#mode option")]
    assert {"closest", "legible", "time_optimal", "scaled", "exact"} <= set(modes)

    formats = [o.get_attribute("value")
               for o in driver.find_elements("css selector", "#format option")]
    ros = [f for f in formats if f.startswith("ros")][-1]  # ROS JSON: plotted as well

    profile = tmp_path / "profile.json"
    profile.write_text(json.dumps({"dt": 0.05, "speed": [0.0, 0.05, 0.15, 0.25, 0.3, 0.28,
                                                         0.2, 0.1, 0.04, 0.0]}))
    setups = {
        "baxter": lambda: _set(driver, "plane", "frontal"),
        "icub": lambda: (_choose(driver, "source", "carefulness"),
                         _set(driver, "carefulness", "0.3"), _choose(driver, "goal", "waypoints")),
        "panda": lambda: (_choose(driver, "goal", "plane"), _choose(driver, "source", "style"),
                          _set(driver, "style", "not_careful"), _set(driver, "plane", "sagittal"),
                          _set(driver, "repetitions", "2"), _set(driver, "format", ros)),
        "ur5e": lambda: (_set(driver, "format", "columnar"), _choose(driver, "source", "profile"),
                         driver.find_element("id", "profile-file").send_keys(str(profile)),
                         _wait(driver, lambda: "10 samples" in driver.find_element(
                             "id", "profile-info").text, 5, "the profile to be read"),
                         _set(driver, "repetitions", "1")),
    }
    for robot in ROBOTS:
        _set(driver, "robot", robot)
        setups[robot]()
        _submit(driver, "done")
        page = driver.execute_script("""
            const s = window.gestoPlayground;
            return {robot: s.response.robot, executed: s.response.speeds.executed_mean !== null,
                    dof: s.trajectory.joint_names.length, frames: s.frames.frames.length,
                    points: s.frames.points.length, time: s.trajectory.time.length,
                    format: s.request.format, goal: s.response.path.goal};""")
        assert page["robot"] == robot and page["executed"], page
        assert page["format"] == (ros if robot == "panda" else "columnar"), page
        assert page["frames"] >= 2 and page["points"] == page["dof"] + 2, page

        # The animation at its end (the scrubber pauses it): the whole hand path drawn.
        _set(driver, "scrub", "1000")
        time.sleep(0.1)
        speed = driver.execute_script(INK, "speed-plot", [PLANNED, EXECUTED], 6)
        usage = driver.execute_script(INK, "usage-plot", [PLANNED, EXECUTED, LIMIT], 6)
        arm = driver.execute_script(INK, "arm-view", [ARM, PLANNED], 6)
        assert min(speed) > 200, f"{robot}: speed plot lines missing {speed}"
        assert usage[0] > 50 and usage[1] > 50, f"{robot}: joint-limit bars missing {usage}"
        assert arm[0] > 200 and arm[1] > 30, f"{robot}: arm or hand path missing {arm}"

        warnings = driver.find_elements("css selector", "#warnings li")
        assert warnings and warnings[0].text
        tracking = driver.find_element("id", "tracking").text
        assert "Pearson" in tracking and "path deviation" in tracking, tracking
        assert "executed" in driver.find_element("id", "legibility").text

        # The speed plot answers the mouse.
        from selenium.webdriver.common.action_chains import ActionChains

        canvas = driver.find_element("id", "speed-plot")
        ActionChains(driver).move_to_element_with_offset(canvas, -60, 0).perform()
        _wait(driver, lambda: "planned" in driver.find_element("id", "speed-readout").text, 5,
              "the hover read-out")
        readout = driver.find_element("id", "speed-readout").text
        assert "executed" in readout and "m/s" in readout, readout
        _screenshot(driver, tmp_path, robot)
        ActionChains(driver).move_to_element(driver.find_element("tag name", "h1")).perform()
        if robot == "baxter":  # double-click: speed along the path, with TOPP-RA's envelope
            ActionChains(driver).double_click(canvas).perform()
            time.sleep(0.1)
            envelope = driver.execute_script(INK, "speed-plot", [ENVELOPE], 6)[0]
            ActionChains(driver).double_click(canvas).perform()
            assert envelope > 50, f"no envelope drawn ({envelope} pixels)"
        assert _severe(driver) == [], f"{robot}: console errors"

    # Downloads of the last plan (ur5e): JSON, CSV, and the ROS 2 bag where it exists.
    trajectory = driver.execute_script("return window.gestoPlayground.response.trajectory")
    driver.find_element("id", "download-json").click()
    assert json.loads(_download(downloads, ".json").read_text()) == trajectory
    driver.find_element("id", "download-csv").click()
    rows = list(csv.reader(io.StringIO(_download(downloads, ".csv").read_text())))
    names = trajectory["joint_names"]
    assert rows[0][:2] == ["time", f"position_{names[0]}"] and rows[0][-1] == "hand_z"
    assert len(rows) == len(trajectory["time"]) + 1
    assert float(rows[-1][0]) == pytest.approx(trajectory["time"][-1])
    assert [float(v) for v in rows[5][1:1 + len(names)]] == pytest.approx(
        trajectory["positions"][4])
    bag_button = driver.find_element("id", "download-bag")
    if _has_bag_route(server):
        _set(driver, "bag-storage", "mcap")
        bag_button.click()
        _wait(driver, lambda: _status(driver) in ("done", "error"), 30, "the bag")
        assert _status(driver) == "done", _problem(driver)
        bag = _download(downloads, ".mcap")
        assert bag.read_bytes()[:5] == b"\x89MCAP", bag.read_bytes()[:16]
    else:
        assert not bag_button.is_enabled()
        assert "no /v1/trajectories/bag" in bag_button.get_attribute("title")
    assert _severe(driver) == [], "console errors in the downloads"

    # Problems the service answers are shown: an unreachable target, an invalid field.
    _set(driver, "robot", "baxter")
    _choose(driver, "source", "style")
    _choose(driver, "goal", "target")
    for axis in "xyz":
        _set(driver, f"target-{axis}", "5")
    _submit(driver, "error")
    problem = _problem(driver)
    assert problem["shown"] and problem["title"] == "Unprocessable request", problem
    assert "reach" in problem["detail"], problem
    _choose(driver, "goal", "plane")
    _set(driver, "repetitions", "99")
    _submit(driver, "error")
    problem = _problem(driver)
    assert "repetitions" in problem["errors"], problem
    logged = _severe(driver)
    assert logged and all("status of 422" in m for m in logged), logged
    _screenshot(driver, tmp_path, "problem")


# --- the routes themselves, without a browser -----------------------------------------------


def test_playground_routes(client):
    root = client.get("/", follow_redirects=False)
    assert root.status_code == 307 and root.headers["location"] == "playground"
    page = client.get("/playground")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "default-src 'self'" in page.headers["content-security-policy"]
    assert '<meta name="gesto-auth" content="none">' in page.text
    assert "http://" not in page.text and "https://" not in page.text  # nothing from elsewhere
    for name, media in (("playground.js", "text/javascript"), ("playground.css", "text/css")):
        asset = client.get(f"/playground/{name}")
        assert asset.status_code == 200 and asset.headers["content-type"].startswith(media)
        assert "http://" not in asset.text and "https://" not in asset.text
    assert client.get("/playground/../app.py").status_code == 404
    missing = client.get("/playground/secrets.txt")
    assert missing.status_code == 404 and "playground.js" in missing.json()["detail"]
    paths = client.get("/openapi.json").json()["paths"]
    assert not [p for p in paths if "playground" in p or p == "/"], "the page is not API"


def test_frames_are_the_arm_in_space(client):
    robot = client.get("/v1/robots/panda").json()
    start = [j["start"] for j in robot["joints"]]
    answer = client.post("/v1/playground/frames", json={"robot": "panda",
                                                         "positions": [start, start]})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["points"][0] == "base" and body["points"][-1] == robot["end_effector_frame"]
    assert len(body["points"]) == len(start) + 2 and len(body["frames"]) == 2
    assert body["frames"][0][0] == [0.0, 0.0, 0.0]
    assert body["frames"][0][-1] == pytest.approx(robot["hand_start"]["position"], abs=1e-4)

    wrong = client.post("/v1/playground/frames", json={"robot": "panda", "positions": [[0.0]]})
    assert wrong.status_code == 422 and "7 joint values" in wrong.json()["detail"]
    unknown = client.post("/v1/playground/frames", json={"robot": "r2d2", "positions": [[0.0]]})
    assert unknown.status_code == 404 and "panda" in unknown.json()["detail"]
    assert client.post("/v1/playground/frames", json={"robot": "panda", "positions": []}
                       ).status_code == 422
