"""The pictures of docs/view.md: `sourcegrid view` pages drawn in headless Chromium (selenium, as
the browser test drives it) and their canvases saved as PNG.

    python3 bench/view_pictures.py BINARY WING_BODY_GRID

BINARY is a release `sourcegrid`; WING_BODY_GRID the wing-body example's grid
(`sourcegrid mesh examples/wing-body.toml -o out`, then out/wing-body.ugrid). Writes
docs/img/view-*.png and prints how long each page took to write and to draw.
"""
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "crates/sourcegrid/tests/independent"))
from browse_view import browser  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def picture(d, page, name, script):
    start = time.monotonic()
    d.get(page.as_uri())
    WebDriverWait(d, 60).until(lambda d: d.execute_script("return document.body.dataset.ready") == "true")
    drawn = time.monotonic() - start
    d.execute_script(script + "document.getElementById('views').style.display = 'none';"
                     "document.getElementById('readout').style.display = 'none';")
    out = ROOT / "docs/img" / f"view-{name}.png"
    d.find_element(By.ID, "gl").screenshot(str(out))
    return drawn


def main():
    binary, grid = sys.argv[1], Path(sys.argv[2]).resolve()
    shots = [
        # The symmetry plane's side, the first cut inside the domain (y > 0), the cells it cuts.
        ("wing-body", "examples/wing-body.toml", grid,
         "const k = sourcegrid.planes[1].findIndex((y) => y > 0); sourcegrid.setCut(1, k);"
         "sourcegrid.show('edges', false); sourcegrid.setCamera({yaw: 1.45, pitch: 0.25, zoom: 1.25});"),
        ("onera-m6", "examples/onera-m6.toml", None,
         "sourcegrid.setCamera({yaw: -2.4, pitch: 0.6, zoom: 1.0});"),
        ("sources", "docs/cases/sources.toml", None,
         "sourcegrid.show('reaches', false); sourcegrid.setCamera({yaw: -1.9, pitch: 0.75, zoom: 1.1});"),
    ]
    d = browser()
    rows = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name, case, g, script in shots:
                page = Path(tmp) / f"{name}.html"
                cmd = [binary, "view", str(ROOT / case), "-o", str(page)] + (["-g", str(g)] if g else [])
                start = time.monotonic()
                subprocess.run(cmd, check=True)
                written = time.monotonic() - start
                drawn = picture(d, page, name, script)
                rows.append({"page": name, "grid": bool(g), "bytes": page.stat().st_size,
                             "written_s": round(written, 2), "drawn_s": round(drawn, 2)})
    finally:
        d.quit()
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
