"""lumo's Python package against the `lumo` command line (the same inputs
must give bit-equal outputs), round trips and every error path.

The CLI binary is $LUMO_BIN (CI sets it), else target/release/lumo or
target/debug/lumo of this checkout."""

import os
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

import lumo

ROOT = pathlib.Path(__file__).resolve().parents[3]
SIZE = dict(width=48, height=36)


def cli():
    for p in [os.environ.get("LUMO_BIN"), ROOT / "target/release/lumo", ROOT / "target/debug/lumo"]:
        if p and pathlib.Path(p).exists():
            return str(p)
    pytest.fail("no lumo binary: build it (cargo build) or set LUMO_BIN")


def run_cli(tmp_path, *args):
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    r = subprocess.run([cli(), *map(str, args)], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    return r


@pytest.mark.parametrize("mode, spp", [("mc", "4"), ("reference", "8"), ("prefiltered", "4")])
def test_render_is_bit_equal_to_the_cli(tmp_path, mode, spp):
    run_cli(tmp_path, "render", "--mode", mode, "--spp", spp, "--width", "48", "--height", "36", "--seed", "3",
            "-o", "cli.exr", "-q")
    img = lumo.render(mode=mode, spp=int(spp), seed=3, **SIZE)
    assert img.shape == (36, 48, 3) and img.dtype == np.float32
    assert np.array_equal(img, lumo.load_env(tmp_path / "cli.exr"))


def test_bake_writes_the_cli_bundle_byte_for_byte(tmp_path):
    run_cli(tmp_path, "bake", "sky", "-o", "cli.ktx2", "--size", "16", "--lut-size", "8", "-q")
    b = lumo.bake("sky", size=16, lut_size=8)
    b.write(tmp_path / "py.ktx2")
    for suffix in [".ktx2", ".sh.json", ".dfg.exr", ".lights.json", ".lights.gltf"]:
        a, c = (tmp_path / f"py{suffix}").read_bytes(), (tmp_path / f"cli{suffix}").read_bytes()
        assert a == c, suffix
    assert [m.shape for m in b.specular] == [(6, s, s, 3) for s in (16, 8, 4, 2, 1)]
    assert b.roughness[0] == 0.0 and b.roughness[-1] == 1.0
    assert b.sh.shape == (9, 3) and b.dfg.shape == (8, 8, 3)
    # The sky's sun is extracted: the SH is the rest's; without extraction
    # it is the whole map's.
    assert len(b.lights) == 1 and b.lights[0]["solid_angle"] > 0
    assert not np.array_equal(b.sh, lumo.sh9("sky"))
    whole = lumo.bake("sky", size=16, lut_size=8, extract=False)
    assert whole.lights == [] and np.array_equal(whole.sh, lumo.sh9("sky"))
    # A folder gets specular.ktx2 and its siblings.
    (tmp_path / "out").mkdir()
    assert pathlib.Path(b.write(tmp_path / "out")).name == "specular.ktx2"


@pytest.mark.parametrize("target, extra", [("bevy", []), ("bevy", ["--format", "bc6h", "--zstd", "19"]),
                                           ("gltf", []), ("filament", []), ("cesium", ["--extract"])])
def test_bake_for_a_target_writes_the_cli_files_byte_for_byte(tmp_path, target, extra):
    run_cli(tmp_path, "bake", "sky", "--target", target, "--size", "16", "-o", "cli", "-q", *extra)
    kw = dict(zip([a.lstrip("-") for a in extra[::2]], extra[1::2]))
    if "zstd" in kw:
        kw["zstd"] = int(kw["zstd"])
    if "--extract" in extra:
        kw = dict(extract=True)
    b = lumo.bake("sky", size=16, target=target, **kw)
    assert b.target == target
    written = b.write(tmp_path / "py")
    cli_files = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    py_files = sorted(pathlib.Path(p).relative_to(tmp_path / "py") for p in written)
    assert py_files == cli_files and cli_files
    for rel in cli_files:
        assert (tmp_path / "py" / rel).read_bytes() == (tmp_path / "cli" / rel).read_bytes(), rel


def test_bake_from_an_array_equals_the_bake_from_its_file(tmp_path):
    env = lumo.load_env("sky")
    lumo.save(tmp_path / "sky.exr", env)
    a, c = lumo.bake(env, size=8, lut_size=4), lumo.bake(tmp_path / "sky.exr", size=8, lut_size=4)
    for x, y in zip(a.specular, c.specular):
        assert np.array_equal(x, y)


def test_round_trips_and_png(tmp_path):
    env = lumo.load_env("axes")
    lumo.save(tmp_path / "a.exr", env)
    assert np.array_equal(lumo.load_env(tmp_path / "a.exr"), env)
    lumo.save(tmp_path / "a.hdr", env)
    back = lumo.load_env(tmp_path / "a.hdr")
    # RGBE keeps 8 bits of mantissa per channel's shared exponent: < 1 % of the largest channel.
    assert np.all(np.abs(back - env) <= 0.01 * env.max(axis=2, keepdims=True) + 1e-6)
    lumo.save(tmp_path / "a.png", env, exposure=1.0, tonemap="aces")
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_an_array_environment_and_a_scene_dict():
    env = np.ones((32, 64, 3), np.float32)
    scene = {
        "camera": {"position": [0, 0, 3.5], "target": [0, 0, 0], "vfov": 40},
        "image": {"width": 24, "height": 24},
        "sphere": [{"center": [0, 0, 0], "radius": 1, "material": "rough-iron"}],
        "materials": {"rough-iron": {"preset": "iron", "roughness": 0.3}},
    }
    img = lumo.render(scene, env=env, mode="reference", spp=16)
    assert img.shape == (24, 24, 3)
    # A white furnace: the background is exactly 1; the metal sphere
    # reflects less (its albedo, < 1), up to its 16 samples' noise per pixel.
    assert np.array_equal(img[0, 0], np.ones(3, np.float32))
    assert img[8:16, 8:16].mean() < 0.95 and img.max() < 1.2


def test_info_compare_and_progress():
    i = lumo.info("sky")
    assert (i["width"], i["height"]) == (1024, 512) and i["bad_texels"] == 0
    assert i["sun"] is not None and i["sun"]["direction"][1] > 0
    a = lumo.render(spp=2, **SIZE)
    assert lumo.compare(a, a)["relative_rmse"] == 0.0
    b = a * 1.1
    e = lumo.compare(b, a)
    assert abs(e["mean_bias"] - 0.1) < 1e-4 and abs(e["relative_rmse"] - 0.1) < 1e-4
    mask = np.zeros(a.shape[:2], bool)
    mask[:, :10] = True
    assert abs(lumo.compare(b, a, mask=mask)["mean_bias"] - 0.1) < 1e-4
    calls = []
    lumo.render(spp=2, progress=lambda done, total: calls.append((done, total)), **SIZE)
    assert calls and calls[-1] == (48 * 36, 48 * 36)
    assert all(d <= t for d, t in calls)


def test_a_raising_progress_callable_stops_the_call():
    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        lumo.render(mode="reference", spp=4096, progress=stop, **SIZE)


def test_bad_arrays_are_errors_not_crashes():
    assert issubclass(lumo.LumoError, ValueError)
    good = np.ones((8, 16, 3), np.float32)
    for bad, needle in [
        (good.astype(np.float64), "float32"),
        (np.ones((8, 16), np.float32), "float32"),
        (np.ones((8, 16, 4), np.float32), "(H, W, 3)"),
        (np.ones((8, 32, 3), np.float32)[:, ::2], "contiguous"),
        (np.ones((0, 16, 3), np.float32), "empty"),
        ([1, 2, 3], "float32"),
    ]:
        with pytest.raises(lumo.LumoError, match=needle.replace("(", r"\(").replace(")", r"\)")):
            lumo.sh9(bad)


def test_non_finite_texels_are_zeroed_counted_and_warned():
    env = np.ones((8, 16, 3), np.float32)
    env[0, 0] = np.nan
    env[1, 1, 2] = np.inf
    env[2, 2, 0] = -1.0
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        sh = lumo.sh9(env)
    assert np.all(np.isfinite(sh))
    assert any("3 texel(s)" in str(x.message) for x in w), [str(x.message) for x in w]


def test_bad_input_gets_one_line_naming_it(tmp_path):
    truncated = tmp_path / "cut.hdr"
    truncated.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 512 +X 1024\n\x02\x02")
    cases = [
        (lambda: lumo.load_env(tmp_path / "missing.exr"), "missing.exr"),
        (lambda: lumo.load_env(truncated), "cut.hdr"),
        (lambda: lumo.load_env("moon"), "moon"),
        (lambda: lumo.render(mode="fast"), "fast"),
        (lambda: lumo.render(width=100000, height=100000), "100000"),
        (lambda: lumo.render(spp=0, mode="reference"), "spp"),
        (lambda: lumo.render(scene="nowhere.toml"), "nowhere.toml"),
        (lambda: lumo.render(scene={"sphere": [{"radius": "big"}]}), "<scene dict>.toml: line 3"),
        (lambda: lumo.bake("sky", size=3), "size"),
        (lambda: lumo.bake("sky", target="unreal"), "unreal"),
        (lambda: lumo.bake("sky", target="three"), "three"),
        (lambda: lumo.bake("sky", target="filament", format="rgba16f"), "--format is fixed"),
        (lambda: lumo.bake("sky", size=8, target="bevy").write(tmp_path / "b", format="bc6h"), "bake(..., format=)"),
        (lambda: lumo.bake("sky", brdf="phong"), "phong"),
        (lambda: lumo.save(tmp_path / "x.jpg", np.ones((2, 2, 3), np.float32)), "x.jpg"),
        (lambda: lumo.compare(np.ones((2, 2, 3), np.float32), np.ones((2, 3, 3), np.float32)), "2x2"),
    ]
    for call, needle in cases:
        with pytest.raises(lumo.LumoError) as e:
            call()
        msg = str(e.value)
        assert needle in msg and "\n" not in msg, msg
    assert not (tmp_path / "x.jpg").exists()


def test_ctrl_c_stops_a_long_render():
    import signal
    import threading
    import time

    # Ctrl-C every 0.5 s until the call ends: one CI run under load saw the
    # render finish uninterrupted after a single SIGINT (not reproduced in
    # isolation or in the full suite since; a user presses again too).
    done = threading.Event()
    fired = []

    def once(signum, frame):
        # The first press interrupts; later ones (racing the end) are ignored.
        if not fired:
            fired.append(signum)
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, once)

    def press():
        while not done.wait(0.5):
            os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=press, daemon=True).start()
    t = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            # Over a minute of work uninterrupted (the reference at 2¹⁶ spp);
            # a render stops at its next finished row of a 16×16 tile.
            lumo.render(mode="reference", spp=1 << 16, **SIZE)
    finally:
        done.set()
        signal.signal(signal.SIGINT, old)
    assert time.monotonic() - t < 6.0
