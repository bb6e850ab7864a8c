"""Drive a `sourcegrid view` page in a real browser: Debian's headless Chromium through its
chromedriver (selenium), WebGL through SwiftShader, the network switched off before the page
loads.

    browse_view.py PAGE.html EXPECTED.json SCREENSHOT.png

EXPECTED holds what the case says: the sources' kinds and header lines, and the colours of the
tags the page shows. The script checks the page against it, checks that the screenshot holds
those colours, moves the cut with the keyboard, clicks every source it can reach and reads its
line in the panel, and finds no error in the console. It prints what it measured as JSON and
exits non-zero (with the reason) on the first failure.
"""
import json
import sys
import time
from pathlib import Path

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def browser():
    o = webdriver.ChromeOptions()
    o.binary_location = CHROMIUM
    for arg in ["--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,860",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                "--allow-file-access-from-files"]:
        o.add_argument(arg)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    # The driver is named, so that selenium looks nothing up on the network.
    return webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=o)


def tag_pixels(png, color):
    """Pixels whose colour is the tag's shaded by the page's light (0.35 to 1 of it)."""
    img = Image.open(png).convert("RGB")
    count = 0
    for r, g, b in img.getdata():
        k = (r * color[0] + g * color[1] + b * color[2]) / max(1, sum(c * c for c in color))
        if 0.3 <= k <= 1.05 and all(abs(p - k * c) <= 8 for p, c in zip((r, g, b), color)):
            count += 1
    return count


def main():
    page, expected, shot = Path(sys.argv[1]).resolve(), json.loads(Path(sys.argv[2]).read_text()), sys.argv[3]
    text = page.read_text()
    for attr in ["src=\"http", "href=\"http", "src='http", "href='http"]:
        if attr in text:
            fail(f"{page}: the page refers to the network ({attr}…)")
    d = browser()
    try:
        d.execute_cdp_cmd("Network.enable", {})
        d.execute_cdp_cmd("Network.emulateNetworkConditions",
                          {"offline": True, "latency": 0, "downloadThroughput": 0, "uploadThroughput": 0})
        start = time.monotonic()
        d.get(page.as_uri())
        try:
            WebDriverWait(d, 60).until(lambda d: d.execute_script("return document.body.dataset.ready") == "true")
        except Exception:
            fail(f"{page}: not ready in 60 s; the page says: {d.find_element(By.ID, 'error').text!r}; "
                 f"console: {d.get_log('browser')}")
        ready = time.monotonic() - start
        sg = d.execute_script("return window.sourcegrid")
        got = [(s["kind"], s["line"]) for s in sg["sources"]]
        want = [(s["kind"], s["line"]) for s in expected["sources"]]
        if got != want:
            fail(f"{page}: sources {got}, the case has {want}")
        if sg["triangles"] <= 0 or sg["faces"] != expected["faces"]:
            fail(f"{page}: {sg['triangles']} triangles of {sg['faces']} faces; the model has {expected['faces']} faces")

        d.save_screenshot(shot)
        colours = {t["name"]: tag_pixels(shot, t["color"]) for t in expected["shown_tags"]}
        if not any(n >= 200 for n in colours.values()):
            fail(f"{page}: the screenshot shows none of the tags' colours: {colours}")

        before = sg["cut"]
        d.find_element(By.ID, "slider").send_keys(Keys.ARROW_LEFT)
        after = d.execute_script("return window.sourcegrid.cut")
        if after["value"] == before["value"] or after["axis"] != before["axis"]:
            fail(f"{page}: the slider moved, the cut is {after}, was {before}")
        d.execute_script("document.querySelector('input[name=axis][value=\"0\"]').click()")
        across = d.execute_script("return window.sourcegrid.cut")
        if across["axis"] != "x" or not 0 < across["min_spacing"] <= across["max_spacing"]:
            fail(f"{page}: the x cut is {across}")

        canvas = d.find_element(By.ID, "gl")
        size = canvas.size
        clicked = []
        for k, s in enumerate(expected["sources"]):
            at = d.execute_script(f"return window.sourcegrid.screenOf({k})")
            if at is None:
                continue
            ActionChains(d).move_to_element_with_offset(
                canvas, int(at["x"] - size["width"] / 2), int(at["y"] - size["height"] / 2)).click().perform()
            picked = d.execute_script("return window.sourcegrid.picked")
            panel = d.find_element(By.ID, "panel").text
            if picked != k or f"line {s['line']}" not in panel:
                fail(f"{page}: clicked source {k + 1} at {at}: picked {picked}, the panel says {panel!r}")
            clicked.append(k)
        if expected["sources"] and not clicked:
            fail(f"{page}: no source could be clicked")

        errors = [e for e in d.get_log("browser") if e["level"] == "SEVERE"]
        if errors:
            fail(f"{page}: errors in the console: {errors}")
        print(json.dumps({"ready_seconds": ready, "triangles": sg["triangles"], "clicked": clicked,
                          "tag_pixels": colours, "cut": [before, after, across]}))
    finally:
        d.quit()


if __name__ == "__main__":
    main()
