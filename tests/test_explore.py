"""``rockflex explore``: the computation behind the page against the Python API and the
paper's map study (an independent method: the secular equation), the JSON endpoint and
its bad inputs over real HTTP, and the page itself in a real headless browser (Debian's
chromium driven by selenium): it loads, a change of the aspect ratio changes the θ_max
shown — to the number ``rf.simulate`` gives — without a reload, and logs no console error.
The browser test skips only when chromium, chromedriver or selenium is absent; CI
(``.ci/run``) installs them."""
from __future__ import annotations

import copy
import json
import os
import shutil
import threading
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import rockflex as rf
from rockflex.cli import main
from rockflex.errors import InputError
from rockflex.explore import DEFAULTS, evaluate, make_server
from rockflex.explore.compute import MAP_GRID, envelope, ratio_map
from rockflex.studies.frequency_study import frequency_ratios

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
SCREENSHOT = ROOT / "docs" / "figures" / "explore.png"
MARKER_X = "return document.querySelector('#map-1 .marker').getAttribute('cx')"


def _doc(**base):
    d = copy.deepcopy(DEFAULTS)
    d["system"]["base"].update(base)
    return d


# ----------------------------------------------------------------------------- the numbers
def test_evaluate_equals_the_python_api():
    doc = _doc(aspect_ratio=6.0)
    out = evaluate(doc)
    system = rf.system_from_dict(doc["system"])
    rec = rf.get_record(doc["record"])
    for model in ("full", "surrogate"):
        r = rf.simulate(system, rec, model=model, energy=False)
        got = out[model]
        assert got["theta_max"] == r.theta_max and got["base_shear_max"] == r.base_shear_max
        assert got["roof_displacement_max"] == r.roof_displacement_max and got["uplifts"] == r.uplifts
        # the drawn envelope keeps the peak of the series
        assert max(abs(v) for v in got["theta"]["y"]) == pytest.approx(np.abs(r.theta).max(), rel=1e-12)
    assert out["surrogate"]["modes"] == 1 and out["full"]["modes"] == 10
    np.testing.assert_array_equal(out["modes"]["ratios"], rf.uplifted_modes(system).ratios)
    assert out["system"]["theta_ov"] == system.overturning_angle
    json.dumps(out, allow_nan=False)


def test_envelope_keeps_extremes_in_time_order():
    t = np.linspace(0.0, 10.0, 10001)
    y = np.sin(7.3 * t) * np.exp(-0.1 * t)
    tt, yy = envelope(t, y, buckets=100)
    assert len(tt) <= 200 and np.all(np.diff(tt) > 0)
    assert max(yy) == y.max() and min(yy) == y.min()
    assert envelope(t[:50], y[:50], buckets=100) == (t[:50].tolist(), y[:50].tolist())


@pytest.mark.parametrize("base,extra", [("foundation", {}), ("podium", {"gamma": 5.0, "eta": 8.0})])
def test_ratio_map_agrees_with_the_secular_equation(base, extra):
    """The map (rocking-phase eigenproblem) against the paper study's secular equation
    (frequency_ratios, Eq 28/30), on every third node."""
    m = ratio_map("flexural", 10, base, extra.get("gamma", 10.0), extra.get("eta"))
    ar, T = np.array(m["aspect_ratio"])[::3], np.array(m["period"])[::3]
    ref = frequency_ratios("flexural", 10, base, ar, T, **extra)
    np.testing.assert_allclose(np.array(m["ratio"])[:, ::3, ::3], ref["ratio"].values, rtol=1e-9)
    np.testing.assert_allclose(np.array(m["p_over_omega1"])[::3, ::3], ref["p_over_omega1"].values,
                               rtol=1e-12)
    assert np.array(m["ratio"]).shape == (2,) + MAP_GRID


def test_the_system_sits_on_its_map():
    """A system on a map node: its own uplifted ratios are the map's value there."""
    m0 = ratio_map("shear", 10, "foundation", 10.0, None)
    doc = _doc(aspect_ratio=m0["aspect_ratio"][4])
    doc["system"]["building"]["period"] = m0["period"][6]
    out = evaluate(doc)
    m = out["map"]
    assert m["point"] == pytest.approx([m0["aspect_ratio"][4], m0["period"][6]], rel=1e-9)
    assert m["ratio"][0][4][6] == pytest.approx(out["modes"]["ratios"][0], rel=1e-9)
    assert m["ratio"][1][4][6] == pytest.approx(out["modes"]["ratios"][1], rel=1e-9)
    custom = _doc(mass=5e4)                                       # not the Fig 3 family: no map
    assert evaluate(custom)["map"] is None


@pytest.mark.parametrize("doc,field", [
    ({"scale": -1}, "scale"), ({"scale": float("nan")}, "scale"), ({"scale": "2"}, "scale"),
    ({"record": "XX99"}, "record"), ({"record": 3}, "record"), ({"colour": 1}, "colour"),
    ({"system": {"building": {"kind": "shear", "stories": 10, "period": 0},
                 "base": {"kind": "foundation", "aspect_ratio": 5}}}, "building.period"),
    ({"system": {"building": {"kind": "shear", "stories": 99, "period": 1},
                 "base": {"kind": "foundation", "aspect_ratio": 5}}}, "building.stories"),
    ({"system": {"building": {"kind": "shear", "stories": 10, "period": 1},
                 "base": {"kind": "podium", "aspect_ratio": 5, "gamma": -2}}}, "base.gamma"),
    ([1, 2], "request"),
])
def test_bad_choices_name_the_field(doc, field):
    with pytest.raises(InputError) as exc:
        evaluate(doc)
    assert exc.value.field == field


# ----------------------------------------------------------------------------- over HTTP
@pytest.fixture(scope="module")
def server():
    srv = make_server("127.0.0.1", 0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


def _post(url, body: bytes, headers=None):
    req = urllib.request.Request(url + "/api/run", data=body, method="POST",
                                 headers={"Content-Type": "application/json", **(headers or {})})
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_http_page_options_and_run(server):
    with urllib.request.urlopen(server + "/", timeout=30) as r:
        page = r.read().decode()
    assert r.headers["Content-Type"].startswith("text/html") and "rockflex explorer" in page
    assert "http://" not in page.replace("http://www.w3.org/2000/svg", "")   # nothing fetched from elsewhere
    with urllib.request.urlopen(server + "/api/options", timeout=30) as r:
        opts = json.loads(r.read())
    assert opts["defaults"] == DEFAULTS and len(opts["records"]) == 44 + 56
    status, out = _post(server, json.dumps(_doc(aspect_ratio=7.0)).encode())
    assert status == 200 and out["full"]["theta_max"] == evaluate(_doc(aspect_ratio=7.0))["full"]["theta_max"]


@pytest.mark.parametrize("body,field", [
    (b"{not json", "request"), (json.dumps({"scale": -2}).encode(), "scale"),
    (json.dumps({"record": "FF99z"}).encode(), "record"), (b"", "request"),
])
def test_http_bad_input_is_a_400_naming_the_field(server, body, field):
    status, out = _post(server, body)
    assert status == 400 and out["field"] == field and out["error"].startswith(f"{field}: ")
    assert "\n" not in out["error"] and "Traceback" not in out["error"]


def test_http_refuses_other_hosts_and_paths(server):
    status, out = _post(server, b"{}", headers={"Host": "attacker.example"})
    assert status == 403
    with pytest.raises(urllib.error.HTTPError) as exc:
        urllib.request.urlopen(server + "/etc/passwd", timeout=30)
    assert exc.value.code == 404


def test_another_binding_answers_any_host():
    """Bound to an address the user chose (--host; here 127.0.0.2, another loopback address
    on Linux), the Host check is the user's business: a request naming any host is answered."""
    try:
        srv = make_server("127.0.0.2", 0)
    except InputError:
        pytest.skip("127.0.0.2 cannot be bound here")
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        status, out = _post(f"http://127.0.0.2:{srv.server_address[1]}", b'{"scale": -1}',
                            headers={"Host": "explorer.example"})
        assert status == 400 and out["field"] == "scale"              # answered, not refused (403)
    finally:
        srv.shutdown()
        srv.server_close()


def test_cli_bad_port_is_one_line_exit_2(capsys):
    assert main(["explore", "--port", "70000", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: port: ") and err.count("\n") == 1


def test_cli_port_in_use_is_one_line_exit_2(capsys):
    import socket
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        assert main(["explore", "--port", str(taken.getsockname()[1]), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: port: cannot listen on 127.0.0.1:") and err.count("\n") == 1


def test_cli_serves_the_page(tmp_path):
    """``rockflex explore --port 0 --no-browser`` in a subprocess: it says where it listens,
    serves the page there, and stops on SIGINT (Ctrl-C) with status 0."""
    import signal
    import subprocess
    import sys
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    # SIGINT as at a terminal: a runner started in the background of a non-interactive shell
    # ignores it, and an interpreter started with it ignored keeps it ignored (no Ctrl-C)
    proc = subprocess.Popen([sys.executable, "-m", "rockflex.cli", "explore", "--port", "0", "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        line = proc.stdout.readline()
        assert line.startswith("rockflex explorer at http://localhost:"), line + proc.stderr.read()
        url = line.split()[3]
        with urllib.request.urlopen(url, timeout=30) as r:
            assert "rockflex explorer" in r.read().decode()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_binds_this_machine_by_default():
    import inspect

    from rockflex.explore.server import HOST, serve
    assert HOST == "127.0.0.1" and inspect.signature(serve).parameters["host"].default == HOST
    srv = make_server(port=0)
    try:
        assert srv.server_address[0] == "127.0.0.1"
    finally:
        srv.server_close()


# ----------------------------------------------------------------------------- in a browser
def _find(path: str) -> str | None:
    return path if Path(path).exists() else shutil.which(Path(path).name)


def _browser():
    chromium, driver = _find(CHROMIUM), _find(CHROMEDRIVER)
    missing = [name for name, p in (("chromium", chromium), ("chromedriver", driver)) if p is None]
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the selenium package")
    if missing and os.environ.get("ROCKFLEX_REQUIRE_BROWSER"):        # CI (.ci/run) installs them
        pytest.fail(f"ROCKFLEX_REQUIRE_BROWSER is set but {', '.join(missing)} is missing")
    if missing:
        pytest.skip(f"no headless browser here ({', '.join(missing)} missing; "
                    "apt-get install chromium chromium-driver, pip install selenium; .ci/run does)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1400,1250",
              "--disable-gpu"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=opts)


@pytest.fixture(scope="module")
def browser():
    driver = _browser()
    yield driver
    driver.quit()


def _shown(driver, cell: str, expect=None, timeout: float = 60.0) -> float:
    """The full-precision value of a peak cell once it is shown (and equals ``expect``,
    if given; the page may show an intermediate state while keys are typed)."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    def value(d):
        v = d.find_element("id", cell).get_attribute("data-value")
        return float(v) if v else None

    try:
        return WebDriverWait(driver, timeout).until(
            lambda d: value(d) if value(d) is not None and expect in (None, value(d)) else False)
    except TimeoutException:
        pytest.fail(f"#{cell} shows {value(driver)!r}, not {expect!r}, after {timeout:g} s")


def test_page_in_a_headless_browser(browser, server, tmp_path):
    browser.get(server + "/")
    first = _shown(browser, "theta-max-full")
    assert first == evaluate(DEFAULTS)["full"]["theta_max"]
    assert browser.find_element("id", "ratio-1")
    assert len(browser.find_elements("css selector", ".marker")) == 2            # one on each map
    marker = browser.execute_script(MARKER_X)
    browser.execute_script("window.__sameDocument = true")        # gone if the page reloaded
    doc = _doc(aspect_ratio=8.0)
    system = rf.system_from_dict(doc["system"])
    expect = rf.simulate(system, rf.get_record(doc["record"]), model="full", energy=False).theta_max
    assert expect != first
    box = browser.find_element("id", "aspect-ratio")
    box.clear()
    box.send_keys("8")
    assert _shown(browser, "theta-max-full", expect) == expect
    two = rf.simulate(system, rf.get_record(doc["record"]), energy=False).theta_max
    assert _shown(browser, "theta-max-surrogate", two) == two
    assert browser.execute_script("return window.__sameDocument === true")
    assert browser.execute_script(MARKER_X) != marker                              # the point moved
    assert browser.find_element("id", "status").get_attribute("class") != "error"
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []
    # a choice rockflex cannot take: one line naming the field, the last good numbers stay
    period = browser.find_element("id", "period")
    period.clear()
    period.send_keys("0")
    from selenium.webdriver.support.ui import WebDriverWait
    status = WebDriverWait(browser, 60).until(
        lambda d: d.find_element("id", "status") if d.find_element("id", "status").get_attribute("class")
        == "error" else False)
    assert status.text.startswith("building.period: ") and "\n" not in status.text
    assert _shown(browser, "theta-max-full") == expect
    period.clear()
    period.send_keys("1")
    WebDriverWait(browser, 60).until(lambda d: d.find_element("id", "status").get_attribute("class") == "")
    logged = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert all("status of 400" in e["message"] for e in logged)      # the refused request, nothing else
    # the docs' screenshot: rewritten with ROCKFLEX_UPDATE_FIGURES=1 (else a copy in tmp, so a
    # test run leaves the checkout as it was)
    shot = SCREENSHOT if os.environ.get("ROCKFLEX_UPDATE_FIGURES") else tmp_path / "explore.png"
    assert browser.save_screenshot(str(shot))
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000
