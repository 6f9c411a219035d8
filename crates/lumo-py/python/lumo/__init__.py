"""lumo: physically based image-based lighting from Python.

Load HDR environment maps as numpy arrays, bake prefiltered IBL (a GGX cube
with its mips, SH9 irradiance, a DFG table), render lumo's scenes with its
estimators (``mc``, the ``reference`` path tracer, ``prefiltered``) and
compare images — the same code, and the same values, as the ``lumo``
command line.

Arrays are float32, C-contiguous, rows top first: an environment (equirect)
is ``(H, W, 3)`` linear radiance; a cube mip is ``(6, s, s, 3)`` with faces
in the KTX2/Vulkan order +X, -X, +Y, -Y, +Z, -Z. Errors raise
:class:`LumoError` (a ``ValueError``) with the CLI's one-line message.

Example::

    import lumo
    env = lumo.load_env("studio.hdr")           # (H, W, 3) float32
    b = lumo.bake(env, size=256)                # prefiltered IBL
    mip3 = b.specular[3]                        # (6, 32, 32, 3), roughness b.roughness[3]
    b.write("out/studio.ktx2")                  # the bundle `lumo bake` writes
    img = lumo.render(env=env, spp=16)          # the test scene under that map
    ref = lumo.render(env=env, mode="reference", spp=256)
    print(lumo.compare(img, ref)["relative_rmse"])
"""

from . import _lumo
from ._lumo import Bake, LumoError, compare, info, load_env, save, sh9

__all__ = ["Bake", "LumoError", "bake", "compare", "info", "load_env", "render", "save", "sh9"]


def bake(env, size=None, samples=None, brdf="frostbite", target="lumo", *, mips=None, lut_size=None,
         mapping=None, device="cpu", threads=None, progress=None, extract=None, format=None, zstd=None,
         irradiance_size=None):
    """Bake precomputed IBL from ``env`` (an ``(H, W, 3)`` float32 array, a
    path to an .hdr/.exr/.ktx2, or a built-in name: ``"sky"``, ``"white"``,
    ``"axes"``) for ``target``: ``"lumo"`` (lumo's bundle), ``"bevy"``,
    ``"gltf"`` (glTF-IBL-Sampler's layout), ``"filament"`` (cmgen's) or
    ``"cesium"`` (docs/targets.md; three.js prefilters the map itself, so
    ``"three"`` is the command's alone).

    Every ``None`` is the target's preset, resolved as ``lumo bake``
    resolves its flags, so ``lumo.bake(x, target=T, size=S).write(DIR)``
    writes the files ``lumo bake x --target T --size S -o DIR`` writes.
    ``size`` is mip 0's face size (a power of two in 4..4096; lumo 256);
    ``samples`` caps the GGX samples per texel; ``brdf`` is the DFG table's
    model; ``mapping`` is ``"linear"`` (mip m of M at roughness m/(M-1)) or
    ``"filament"``; ``format`` the KTX2 texels (``"rgba16f"``,
    ``"rgba32f"``, ``"b10g11r11"``, ``"rgb9e5"``, ``"bc6h"``), ``zstd`` the
    Zstandard level (0: none). ``progress``, if given, is called as
    ``progress(done, total)`` from the calling thread. ``extract`` takes the
    map's bright sources (a sun, softboxes) out as cap lights
    (:attr:`Bake.lights`; the SH and mips >= 1 hold the rest, mip 0 the
    whole map): the default for ``"lumo"``, as ``lumo bake`` does;
    ``False`` is ``--no-extract``. Returns a :class:`Bake`.
    """
    return _lumo.bake(env, size, samples, brdf, target, mips, lut_size, mapping, device, threads, progress,
                      extract, format, zstd, irradiance_size)


def render(scene=None, env=None, mode="mc", spp=None, width=None, height=None, seed=0, device="cpu", *,
           brdf=None, bounces=1, diffuse_spp=None, specular_spp=None, threads=None, progress=None):
    """Render a scene to an ``(H, W, 3)`` float32 array of linear radiance.

    ``scene`` is a built-in name (``"spheres"``, the default; ``"layered"``,
    ``"overlap"``), a TOML scene or glTF model path, or a dict with the
    scene TOML's keys (``{"camera": {...}, "sphere": [{...}, ...]}``).
    ``env`` overrides the scene's environment (array, path or built-in
    name). ``mode`` is ``"mc"``, ``"reference"`` or ``"prefiltered"``;
    ``spp`` as the CLI's ``--spp``; ``device`` ``"cpu"``, ``"gpu"`` or
    ``"auto"``. The same arguments give the image ``lumo render`` writes.
    """
    toml = None
    if isinstance(scene, dict):
        toml, scene = _to_toml(scene), None
    elif scene is not None and not isinstance(scene, str):
        scene = str(scene)  # a path-like
    return _lumo.render(scene, env, mode, spp, width, height, seed, device, brdf, bounces, diffuse_spp,
                        specular_spp, threads, progress, toml)


def _value(v):
    """One TOML value (numbers, strings, booleans and arrays of them)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if hasattr(v, "tolist"):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise LumoError(f"scene dict: cannot write {type(v).__name__} value {v!r} as TOML")


def _to_toml(d, prefix=""):
    """A dict with the scene TOML's shape as TOML text: scalars first, then
    tables, then arrays of tables (``sphere = [{...}, ...]`` → ``[[sphere]]``)."""
    lines, tables, arrays = [], [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, (list, tuple)) and v and all(isinstance(x, dict) for x in v):
            arrays.append((k, v))
        else:
            lines.append(f"{k} = {_value(v)}")
    for k, v in tables:
        name = f"{prefix}{k}"
        lines += ["", f"[{name}]", _to_toml(v, name + ".")]
    for k, v in arrays:
        for item in v:
            name = f"{prefix}{k}"
            lines += ["", f"[[{name}]]", _to_toml(item, name + ".")]
    return "\n".join(lines)
