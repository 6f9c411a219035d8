"""The browser viewer's figures (docs/benchmarks.md, "Browser"): the wasm's
size raw and gzip -9, the time from navigation to the first frame on the
canvas, and frames per second of each mode in a page of the given size.

    python web/bench.py [--size 1280x720] [--frames 8] [--dist web/dist]

Needs web/dist (bash web/build.sh), Selenium, Chromium and chromedriver as
web/tests does; runs headless with the same flags (WebGPU on SwiftShader
where there is no GPU: the figures are then the software rasteriser's, as
`lumo view --bench` on lavapipe is). On a machine with a GPU, drop
--software to let Chromium use it.
"""

import argparse
import gzip
import http.server
import threading
import time
from functools import partial
from pathlib import Path

from selenium import webdriver
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service

ROOT = Path(__file__).resolve().parent


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def dataset(d):
    while True:
        try:
            return d.execute_script("return Object.assign({}, document.getElementById('lumo').dataset)")
        except TimeoutException:
            continue


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="1280x720", help="the page's window size")
    ap.add_argument("--frames", type=int, default=8, help="renderer frames timed per accumulating mode")
    ap.add_argument("--dist", default=str(ROOT / "dist"))
    ap.add_argument("--software", action="store_true", default=True,
                    help="SwiftShader's Vulkan (the default: no GPU here)")
    ap.add_argument("--hardware", dest="software", action="store_false")
    a = ap.parse_args()
    dist = Path(a.dist)
    wasm = (dist / "lumo_web_bg.wasm").read_bytes()
    print(f"web bench wasm {len(wasm) / 2**20:.2f} MiB, gzip -9 {len(gzip.compress(wasm, 9)) / 2**20:.2f} MiB")

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), partial(Quiet, directory=str(dist)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{httpd.server_address[1]}/"
    opts = Options()
    opts.binary_location = "/usr/bin/chromium"
    w, h = a.size.split("x")
    flags = ["--headless=new", "--no-sandbox", "--enable-unsafe-webgpu", "--force-device-scale-factor=1",
             f"--window-size={w},{h}"]
    if a.software:
        flags += ["--use-angle=vulkan", "--enable-features=Vulkan", "--use-vulkan=swiftshader"]
    for f in flags:
        opts.add_argument(f)
    d = webdriver.Chrome(options=opts, service=Service("/usr/bin/chromedriver"))
    try:
        for mode, args in [
            ("mc", "--spp 8 --progressive"),
            ("reference", "--mode reference --spp 8"),
            ("prefiltered", "--mode prefiltered"),
        ]:
            d.get(url + "?args=" + args.replace(" ", "+"))
            t0 = time.time()
            first = None
            while True:
                ds = dataset(d)
                if ds.get("state") == "failed":
                    raise SystemExit(f"web bench {mode}: the page failed: {ds.get('error')}")
                if first is None and int(ds.get("frames") or 0) >= 1:
                    # performance.now() counts from the navigation's start.
                    first = d.execute_script("return performance.now()") / 1e3
                    size = (ds.get("width"), ds.get("height"))
                if first is not None and ds.get("busy") == "0" and int(ds.get("frames") or 0) >= 2:
                    ready = time.time() - t0
                    break
                time.sleep(0.02)
            # Frames after the first (and after any bake): the steady rate.
            f0, t1 = int(dataset(d)["frames"]), time.time()
            target = f0 + a.frames
            if mode == "prefiltered":
                target = min(target, 16)
            while int(dataset(d).get("frames") or 0) < target:
                time.sleep(0.02)
            n, dt = int(dataset(d)["frames"]) - f0, time.time() - t1
            print(f"web bench {mode:<12} {size[0]}x{size[1]} first frame {first:.2f} s after navigation, "
                  f"{n / dt:.2f} fps ({1e3 * dt / max(n, 1):.0f} ms/frame over {n} frames; "
                  f"steady after {ready:.1f} s, any bake included)")
    finally:
        d.quit()
        httpd.shutdown()


if __name__ == "__main__":
    main()
