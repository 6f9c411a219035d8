"""lumo's viewer in a real browser: headless Chromium (Debian's chromium and
chromium-driver, driven by Selenium) opens web/dist (web/build.sh's output,
served by a local HTTP server), waits for the viewer's frames, reads the
canvas, and compares it with `lumo render --device gpu` of the same view.

Chromium without a GPU gives WebGPU on SwiftShader (its software Vulkan)
with --enable-unsafe-webgpu; the test says which adapter it ran on. The
native side runs on Mesa's lavapipe: two software rasterisers, two shader
compilers. The tolerance is the tone-mapped 8-bit image's: the two agree
to a step on most channels (float rounding of two compilers through the
same maths), and a few pixels where a sample falls on either side of an
edge in one of them differ more; see ``assert_close``.

Environment: LUMO_BIN (the native CLI), LUMO_WEB_DIST (default web/dist),
CHROMIUM (default /usr/bin/chromium), CHROMEDRIVER (default
/usr/bin/chromedriver).
"""

import http.server
import io
import json
import math
import os
import struct
import subprocess
import threading
import time
from functools import partial
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DIST = Path(os.environ.get("LUMO_WEB_DIST", ROOT / "web" / "dist"))
LUMO = os.environ.get("LUMO_BIN", str(ROOT / "target" / "debug" / "lumo"))

webdriver = pytest.importorskip("selenium.webdriver")
Image = pytest.importorskip("PIL.Image")


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    if not (DIST / "lumo_web_bg.wasm").exists():
        pytest.fail(f"{DIST}: no lumo_web_bg.wasm (run bash web/build.sh first)")
    handler = partial(QuietHandler, directory=str(DIST))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}/"
    httpd.shutdown()


# The page's size: the canvas is everything below the file bar; the viewer
# draws its image 1:1 from the canvas' top-left corner, the panel beside it.
WINDOW = (900, 560)


def chromium(webgpu=True, downloads=None):
    """Headless Chromium at the test window's size, with WebGPU (on
    SwiftShader where there is no GPU) or without it; files the page
    downloads go to the folder `downloads`."""
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    opts.binary_location = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    flags = [
        "--headless=new",
        "--no-sandbox",
        "--force-device-scale-factor=1",
        "--force-color-profile=srgb",
        f"--window-size={WINDOW[0]},{WINDOW[1]}",
        *os.environ.get("LUMO_CHROMIUM_FLAGS", "").split(),
    ]
    if webgpu:
        flags += [
            "--enable-unsafe-webgpu",
        # WebGPU on SwiftShader's Vulkan, and the compositor on Vulkan too:
        # without these three, headless Chromium draws the WebGPU canvas
        # but shows (and screenshots) it blank.
            "--use-angle=vulkan",
            "--enable-features=Vulkan",
            "--use-vulkan=swiftshader",
        ]
    for a in flags:
        opts.add_argument(a)
    if downloads:
        opts.add_experimental_option("prefs", {
            "download.default_directory": str(downloads),
            "download.prompt_for_download": False,
            # The page offers one zip; no "download multiple files" prompt.
            "profile.default_content_setting_values.automatic_downloads": 1,
        })
    service = Service(os.environ.get("CHROMEDRIVER", "/usr/bin/chromedriver"))
    d = webdriver.Chrome(options=opts, service=service)
    if downloads:
        d.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)})
    return d


@pytest.fixture(scope="module")
def browser():
    d = chromium()
    yield d
    d.quit()


# The slowest answer of the page to `data` since the last reset: a page
# whose thread is busy (a map decoding) answers late.
SLOWEST = [0.0]


def data(browser, key):
    """One of the canvas' data attributes. A page busy on its thread (a
    map decoding) answers nothing until it is done: asked again then."""
    from selenium.common.exceptions import TimeoutException

    t0 = time.time()
    for _ in range(60):
        try:
            v = browser.execute_script(f"return document.getElementById('lumo').dataset['{key}'] || ''")
            SLOWEST[0] = max(SLOWEST[0], time.time() - t0)
            return v
        except TimeoutException:
            continue
    pytest.fail("the page stayed busy for ten minutes")


def wait_for(browser, what, pred, timeout=240):
    """Poll the canvas' data attributes until `pred` holds."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        if data(browser, "state") == "failed":
            pytest.fail(f"the page failed while waiting for {what}: {data(browser, 'error')}")
        if pred():
            return
        time.sleep(0.25)
    pytest.fail(f"timed out after {timeout} s waiting for {what} (state {data(browser, 'state')!r}, "
                f"frames {data(browser, 'frames')!r}, error {data(browser, 'error')!r})")


def settled_image(browser):
    """Wait until the estimator has all its frames (data-converged) and the
    image has stayed so for a while; return (width, height)."""
    last, same = None, 0
    t0 = time.time()
    while same < 6:
        if time.time() - t0 > 400:
            pytest.fail("the image never settled")
        if data(browser, "state") == "failed":
            pytest.fail(f"the page failed: {data(browser, 'error')}")
        now = (data(browser, "width"), data(browser, "height"), data(browser, "frames"), data(browser, "converged"))
        if now == last and now[3] == "1":
            same += 1
        else:
            same = 0
        last = now
        time.sleep(0.25)
    return int(last[0]), int(last[1])


def settled_pixels(browser):
    """The settled image as the page shows it, and its size: captured, then
    checked to be still the image that settled (the same size and frame
    count); settled and captured again if not."""
    for _ in range(3):
        w, h = settled_image(browser)
        before = (data(browser, "width"), data(browser, "height"), data(browser, "frames"))
        img = canvas_pixels(browser, w, h)
        if (data(browser, "width"), data(browser, "height"), data(browser, "frames")) == before:
            return img, w, h
    pytest.fail("the image kept changing while it was read")


def canvas_pixels(browser, w, h):
    """The canvas as the page shows it (the compositor's copy: a screenshot
    of the window, cropped at the canvas' box), cropped to the image."""
    from selenium.common.exceptions import TimeoutException

    for _ in range(60):
        try:
            png = browser.get_screenshot_as_png()
            break
        except TimeoutException:
            continue
    x, y = browser.execute_script(
        "const r = document.getElementById('lumo').getBoundingClientRect(); return [r.left, r.top]")
    img = Image.open(io.BytesIO(png)).convert("RGB")
    assert img.width >= x + w and img.height >= y + h, (img.size, x, y, w, h)
    return img.crop((round(x), round(y), round(x) + w, round(y) + h))


def render(tmp, name, args, w, h):
    out = tmp / f"{name}.png"
    cmd = [LUMO, "render", "--device", "gpu", "--quiet", *args, "--width", str(w), "--height", str(h), "-o", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{cmd}: {r.stderr}"
    return Image.open(out).convert("RGB")


def srgb_to_linear(v):
    c = v / 255.0
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


LIN = [srgb_to_linear(i) for i in range(256)]


# Where assert_close keeps its images (set per test by the fixture below).
KEEP = [Path(".")]


@pytest.fixture(autouse=True)
def keep_images_in(tmp_path):
    KEEP[0] = tmp_path


def assert_close(name, page, native, rmse_max=0.005):
    """The page's image against the native one: relative RMSE of the
    decoded (linear) values within 0.5 %, and 99.9 % of the channels within
    two 8-bit steps. Measured: 0.00-0.33 %, every channel within one step,
    but for the reference mode's few pixels whose shadow ray grazes a
    sphere (f32 rounding of two shader compilers puts it on either side;
    tests/gpu_render.rs sees the same between lavapipe and the CPU). A wrong
    camera, exposure, tone map, seed, sample count or sub-pixel plan moves
    most pixels by many steps: `lumo render` without `--frames 1` (its
    sub-pixel plan instead of the viewer's one frame at the centres) is
    2.9 % off on axes, another seed 4.8 %, the image shifted by one pixel
    five steps on average."""
    assert page.size == native.size
    # Both images kept for a look: LUMO_WEB_KEEP, else pytest's temporary
    # folder of the test (the last runs' stay under /tmp/pytest-of-$USER).
    keep = Path(os.environ.get("LUMO_WEB_KEEP") or KEEP[0])
    stem = "".join(c if c.isalnum() else "-" for c in name)
    page.save(keep / f"{stem}-page.png")
    native.save(keep / f"{stem}-native.png")
    a, b = page.tobytes(), native.tobytes()
    num = sum((LIN[x] - LIN[y]) ** 2 for x, y in zip(a, b))
    den = sum(LIN[y] ** 2 for y in b)
    rmse = (num / max(den, 1e-30)) ** 0.5
    steps = [abs(x - y) for x, y in zip(a, b)]
    within = sum(1 for s in steps if s <= 2) / len(steps)
    print(f"{name}: page vs native relative RMSE {rmse:.4f}, max |step| {max(steps)}, "
          f"{100 * within:.2f} % of channels within 2 steps")
    assert rmse <= rmse_max, f"{name}: relative RMSE {rmse:.4f}"
    assert within >= 0.999, f"{name}: only {100 * within:.2f} % of channels within 2 steps"


def write_hdr(path, w=64, h=32):
    """A small Radiance HDR (flat RGBE scanlines): a blue-grey sky with a
    warm bright patch, so the spheres show the map's direction."""
    rows = []
    for j in range(h):
        for i in range(w):
            r, g, b = 0.3 + 0.4 * (1 - j / h), 0.4, 0.6
            if abs(i - w // 4) < 3 and abs(j - h // 3) < 3:
                r, g, b = 40.0, 30.0, 20.0
            e = math.frexp(max(r, g, b))[1]
            s = 256.0 / (2.0 ** e)
            rows.append(struct.pack("BBBB", int(r * s), int(g * s), int(b * s), e + 128))
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode()
    path.write_bytes(header + b"".join(rows))


# (what the page is given, what `lumo render` is given): the same view.
CASES = {
    # The viewer's mc is one frame of 8 + 8 at the pixel centres, drawn once
    # per change: `--frames 1` (without it `lumo render` follows the sub-pixel
    # plan, 8 frames of 1 + 1 at 8 positions — another image).
    "mc": ("axes --spp 8", "--env axes --spp 8 --frames 1"),
    "prefiltered": ("axes --mode prefiltered", "--env axes --mode prefiltered"),
    # Three frames of 4 + 4 accumulated = `--spp 24 --frames 3` (the viewer's
    # per-frame count is per lobe; see crates/lumo-cli/tests/view.rs).
    "reference": ("axes --mode reference --spp 4 --target-spp 24", "--env axes --mode reference --frames 3 --spp 24"),
}


@pytest.mark.parametrize("mode", list(CASES))
def test_page_matches_the_native_gpu_render(server, browser, tmp_path, mode):
    page_args, render_args = CASES[mode]
    browser.get(server + "?args=" + page_args.replace(" ", "+"))
    wait_for(browser, "the device", lambda: data(browser, "state") == "running")
    SLOWEST[0] = 0.0
    img, w, h = settled_pixels(browser)
    assert w > 100 and h > 100, (w, h)
    # The prefiltered mode's IBL bakes in the page's Web Worker: the page
    # answers meanwhile (it stalled ~20 s when the bake ran on its thread).
    print(f"{mode}: slowest answer of the page {1000 * SLOWEST[0]:.0f} ms")
    if mode == "prefiltered":
        assert SLOWEST[0] < 2.0, f"the page stalled {SLOWEST[0]:.1f} s during the bake"
    assert_close(f"spheres, axes, {mode}", img,
                 render(tmp_path, mode, render_args.split(), w, h))


def test_the_page_opens_on_the_test_scene_and_loads_files(server, browser, tmp_path):
    browser.get(server)
    wait_for(browser, "the device", lambda: data(browser, "state") == "running")
    assert data(browser, "environment") == "built-in sky"
    img, w, h = settled_pixels(browser)
    # The default page is `lumo view`'s default: the spheres under the sky,
    # one mc frame of 8 + 8 on a software adapter.
    assert_close("spheres, sky, mc 8+8", img,
                 render(tmp_path, "sky", ["--spp", "8", "--frames", "1"], w, h))

    # A map by the file input: it becomes the environment.
    hdr = tmp_path / "patch.hdr"
    write_hdr(hdr)
    browser.find_element("id", "file").send_keys(str(hdr))
    wait_for(browser, "the loaded map", lambda: data(browser, "environment") == "patch.hdr")
    img, w, h = settled_pixels(browser)
    assert_close("spheres, patch.hdr, mc 8+8", img,
                 render(tmp_path, "patch", ["--spp", "8", "--frames", "1", "--env", str(hdr)], w, h))

    # A corrupt file: one error line naming it, in the page; the map stays.
    errors = int(data(browser, "errors") or 0)
    bad = tmp_path / "broken.hdr"
    bad.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n\x02\x02")
    browser.find_element("id", "file").send_keys(str(bad))
    wait_for(browser, "the error line", lambda: int(data(browser, "errors") or 0) > errors)
    line = data(browser, "error")
    shown = browser.find_element("id", "error").text
    print(f"corrupt file: {line}")
    assert "broken.hdr" in line and "\n" not in line, line
    assert "broken.hdr" in shown, shown
    assert data(browser, "environment") == "patch.hdr"


def write_glb(path):
    """A binary glTF: a unit cube turned to show three faces, an orange
    dielectric (roughness 0.5), normals per face."""
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, 1)),
             ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (0, 1, 0)), ((0, 0, -1), (0, 1, 0))]
    pos, nor, idx = [], [], []
    for n, u in faces:
        v = (n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0])
        base = len(pos)
        for a, b in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
            pos.append(tuple(0.5 * (n[k] + a * u[k] + b * v[k]) for k in range(3)))
            nor.append(n)
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    bin_ = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nor)
    bin_ += b"".join(struct.pack("<H", i) for i in idx)
    bin_ += b"\0" * (-len(bin_) % 4)
    nv = len(pos)
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "rotation": [0.3647, 0.2798, 0.1159, 0.8806]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.45, 0.1, 1], "metallicFactor": 0,
                                                "roughnessFactor": 0.5}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
             "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
            {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": len(idx), "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * nv},
                        {"buffer": 0, "byteOffset": 12 * nv, "byteLength": 12 * nv},
                        {"buffer": 0, "byteOffset": 24 * nv, "byteLength": 2 * len(idx)}],
        "buffers": [{"byteLength": len(bin_)}],
    }
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def test_a_gltf_model_dropped_on_the_page_becomes_the_scene(server, browser, tmp_path):
    browser.get(server + "?args=--spp+8")
    wait_for(browser, "the device", lambda: data(browser, "state") == "running")
    settled_image(browser)
    glb = tmp_path / "cube.glb"
    write_glb(glb)
    browser.find_element("id", "file").send_keys(str(glb))
    wait_for(browser, "the model", lambda: data(browser, "meshes") == "1" and data(browser, "spheres") == "0",
             timeout=60)
    img, w, h = settled_pixels(browser)
    assert int(data(browser, "errors") or 0) == 0, data(browser, "error")
    # The page keeps its environment (the sky) and draws the model as `lumo
    # render --scene cube.glb` frames it. Triangles are rasterised (spheres
    # are ray-traced per fragment): SwiftShader and lavapipe snap vertices
    # to different sub-pixel grids, so a silhouette pixel whose centre lies
    # within that snapping of the edge is cube in one and sky in the other —
    # measured 16 of the cube's ~1500 silhouette pixels, each a full
    # cube-to-sky step, 1.2 % of the image's RMSE. Hence 2 % here; the
    # channel count (99.9 % within two steps) is the tight check.
    assert_close("cube.glb, sky, mc 8+8", img,
                 render(tmp_path, "cube", ["--scene", str(glb), "--spp", "8", "--frames", "1"], w, h),
                 rmse_max=0.02)


def test_a_bad_argument_is_one_line_in_the_page(server, browser):
    browser.get(server + "?args=--mode+fast")
    t0 = time.time()
    while data(browser, "state") != "failed" and time.time() - t0 < 60:
        time.sleep(0.25)
    line = data(browser, "error")
    assert data(browser, "state") == "failed", line
    assert "fast" in line and "\n" not in line, line
    assert "fast" in browser.find_element("id", "error").text


def test_without_webgpu_the_page_says_why_in_one_line(server):
    """Chromium without --enable-unsafe-webgpu on Linux offers no WebGPU
    adapter: wgpu falls back to WebGL2, which lumo refuses in one line
    naming what it lacks (not a blank canvas)."""
    d = chromium(webgpu=False)
    try:
        d.get(server)
        t0 = time.time()
        while data(d, "state") != "failed" and time.time() - t0 < 60:
            time.sleep(0.25)
        line = data(d, "error")
        print(f"without WebGPU: {line}")
        assert data(d, "state") == "failed", line
        assert "WebGPU" in line and "\n" not in line, line
        assert "WebGPU" in d.find_element("id", "error").text
    finally:
        d.quit()


def test_the_page_bakes_for_an_engine_and_downloads_the_commands_files(server, tmp_path):
    """The panel's "Bake and download" (here by the page's `lumo.bake`):
    the map on screen baked for Bevy in a Web Worker while the page keeps
    answering, with progress, and downloaded as one zip holding what `lumo
    bake MAP --target bevy -o DIR` writes, byte for byte (the same code and
    the same f32 maths in wasm and natively)."""
    import zipfile

    downloads = tmp_path / "downloads"
    downloads.mkdir()
    d = chromium(downloads=downloads)
    try:
        d.get(server + "?args=--spp+8")
        wait_for(d, "the device", lambda: data(d, "state") == "running")
        hdr = tmp_path / "patch.hdr"
        write_hdr(hdr)
        d.find_element("id", "file").send_keys(str(hdr))
        wait_for(d, "the loaded map", lambda: data(d, "environment") == "patch.hdr")
        t0 = time.time()
        d.execute_script("lumo.bake('bevy')")
        fractions, slowest = set(), 0.0
        while not data(d, "export").startswith(("downloaded", "failed")):
            if time.time() - t0 > 300:
                pytest.fail(f"the bake did not finish: data-export {data(d, 'export')!r}")
            t = time.time()
            state = data(d, "export")
            # The page answers while the worker bakes: its thread is free.
            slowest = max(slowest, time.time() - t)
            if state.startswith("running"):
                fractions.add(state.split()[-1])
            time.sleep(0.1)
        line = data(d, "export")
        took = time.time() - t0
        print(f"bake for bevy in the page: {line}, {took:.1f} s, {len(fractions)} progress values, "
              f"slowest answer {1000 * slowest:.0f} ms")
        assert line.startswith("downloaded patch-bevy.zip"), line
        assert len(fractions) >= 3, f"the progress hardly moved: {sorted(fractions)}"
        assert slowest < 2.0, f"the page stalled {slowest:.1f} s during the bake"
        zpath = downloads / "patch-bevy.zip"
        for _ in range(100):
            if zpath.exists() and not list(downloads.glob("*.crdownload")):
                break
            time.sleep(0.1)
        assert zpath.exists(), f"no download in {downloads}: {list(downloads.iterdir())}"
    finally:
        d.quit()

    cli = tmp_path / "cli"
    r = subprocess.run([LUMO, "bake", str(hdr), "--target", "bevy", "-o", str(cli), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    want = {p.relative_to(cli).as_posix(): p.read_bytes() for p in cli.rglob("*") if p.is_file()}
    with zipfile.ZipFile(zpath) as z:
        got = {n: z.read(n) for n in z.namelist()}
    assert sorted(got) == sorted(want), (sorted(got), sorted(want))
    for name in want:
        assert got[name] == want[name], f"{name}: the page's bytes differ from the command's"
