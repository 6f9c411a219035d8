"""`lumo bake --target gltf` loaded by the glTF Sample Viewer's own KTX
loader, in a real browser: libktx in wasm as @khronosgroup/gltf-viewer
1.1.0 ships it (crates/lumo-cli/tests/consumers, `npm ci --prefix
crates/lumo-cli/tests/consumers`), `new ktxTexture(bytes)` and
`glUpload()` on headless Chromium's WebGL2 (SwiftShader), as the viewer's
KtxDecoder does. Every level and face of the uploaded GL cube is read back
(float RGBA) and compared with the file's texels decoded here from the
KTX2 specification (numpy; the gltf target is RGBA16F, uncompressed):
libktx must keep every face, level, row and bit.

Environment: LUMO_BIN (the native CLI), CHROMIUM, CHROMEDRIVER (as
test_browser.py).
"""

import base64
import http.server
import os
import shutil
import struct
import subprocess
import threading
from functools import partial

import pytest

from test_browser import LUMO, ROOT, QuietHandler, chromium

try:
    import numpy as np
except ImportError:  # CI installs it (.ci/run); elsewhere the test says so
    np = None

CONSUMERS = ROOT / "crates" / "lumo-cli" / "tests" / "consumers"
LIBKTX = CONSUMERS / "node_modules" / "@khronosgroup" / "gltf-viewer" / "dist" / "libs" / "libktx.js"

KTX2_ID = bytes([0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A])
VK_R16G16B16A16_SFLOAT = 97


def ktx2_rgba16f_cube(path):
    """(vkFormat, side, levels), levels[i][face] a (side_i, side_i, 4)
    float32 array, by the KTX2 specification: the 80-byte header, the level
    index (byteOffset, byteLength, uncompressedByteLength as u64 each), a
    level = the six faces one after another, rows top first."""
    b = path.read_bytes()
    assert b[:12] == KTX2_ID, path
    vk, _type_size, side, height, depth, layers, faces, nlevels, scheme = struct.unpack_from("<9I", b, 12)
    assert (height, depth, layers, faces, scheme) == (side, 0, 0, 6, 0), path
    levels = []
    for i in range(nlevels):
        off, length, _ = struct.unpack_from("<3Q", b, 80 + 24 * i)
        s = max(1, side >> i)
        halves = np.frombuffer(b, dtype="<f2", count=length // 2, offset=off)
        levels.append(halves.astype(np.float32).reshape(6, s, s, 4))
    return vk, side, levels


def test_sample_viewers_libktx_uploads_the_gltf_target(tmp_path):
    missing = None
    if np is None:
        missing = "no numpy: pip install numpy"
    elif not LIBKTX.exists():
        missing = f"no {LIBKTX}: run `npm ci --prefix crates/lumo-cli/tests/consumers`"
    if missing:
        if os.environ.get("CI"):
            pytest.fail(missing)
        pytest.skip(missing)
    # The page, libktx beside it, and the bake, served from one folder.
    site = tmp_path / "site"
    site.mkdir()
    shutil.copy(CONSUMERS / "libktx.html", site / "libktx.html")
    (site / "node_modules").symlink_to(CONSUMERS / "node_modules", target_is_directory=True)
    subprocess.run(
        [LUMO, "bake", "sky", "--target", "gltf", "--size", "32", "--samples", "64", "-q", "-o", str(site / "out")],
        check=True,
        env={**os.environ, "XDG_RUNTIME_DIR": "/tmp"},
    )
    files = ["out/sky/ggx/specular.ktx2", "out/sky/lambertian/diffuse.ktx2", "out/sky/charlie/sheen.ktx2"]

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), partial(QuietHandler, directory=str(site)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    d = chromium(webgpu=False)
    try:
        d.set_script_timeout(120)
        d.get(f"http://127.0.0.1:{httpd.server_address[1]}/libktx.html")
        got = d.execute_async_script(
            "const done = arguments[arguments.length - 1];"
            "window.loadKtx(arguments[0]).then(done, e => done({error: String(e)}));",
            files,
        )
    finally:
        d.quit()
        httpd.shutdown()
    assert "error" not in got or not isinstance(got.get("error"), str), got.get("error")

    for f in files:
        vk, side, levels = ktx2_rgba16f_cube(site / f)
        g = got[f]
        assert vk == VK_R16G16B16A16_SFLOAT, f
        assert (g["vkFormat"], g["baseWidth"], g["baseHeight"]) == (vk, side, side), f
        assert g["needsTranscoding"] is False, f
        # glUpload: no error (KTX_SUCCESS, GL_NO_ERROR), a TEXTURE_CUBE_MAP
        # with every level of the file.
        assert (g["error"], g["glError"], g["cube"]) == (0, 0, True), f
        assert len(g["levels"]) == len(levels), f
        for i, (want, lv) in enumerate(zip(levels, g["levels"])):
            s = max(1, side >> i)
            assert lv["side"] == s
            for face in range(6):
                px = np.frombuffer(base64.b64decode(lv["faces"][face]), dtype="<f4").reshape(s, s, 4)
                # Half floats read back as floats: exact.
                assert np.array_equal(px, want[face]), f"{f} level {i} face {face}: max |Δ| {np.abs(px - want[face]).max()}"
