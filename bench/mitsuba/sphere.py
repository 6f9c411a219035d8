#!/usr/bin/env python3
"""Mitsuba 3 render of lumo's one-sphere scene (`Scene::single_sphere`).

Run with the venv that bench/mitsuba/install.sh makes, with the
DRJIT_LIBLLVM_PATH it prints (the LLVM variant needs it):

    export DRJIT_LIBLLVM_PATH=/tmp/lumo-mitsuba/llvm/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1
    /tmp/lumo-mitsuba/bin/python bench/mitsuba/sphere.py \\
        --env /work/shared/assets/envmaps/studio.exr --material ggx --alpha 0.2 \\
        --spp 1024 --seed 0 --output /tmp/m.exr

Prints one JSON line on stdout:
    {"mitsuba", "variant", "seconds", "spp", "seed", "output", ...}
"spp" is the count Mitsuba really rendered: `multijitter` rounds --spp to a
near-square grid (1024, 4096, 16384 stay; 8192 becomes 8280), "spp_requested"
the one asked for.
"seconds" is the render alone: the scene is loaded and a 1-spp warm-up render
is run first (scene upload, envmap sampling tables, small kernels), then the
timed render; the JIT compile of the timed render's own kernel (its sample
count is a literal in Dr.Jit's IR, so no smaller warm-up can compile it) is
taken from Dr.Jit's kernel history and subtracted ("jit_seconds" says how
much; "wall_seconds" is the whole). `--warmup full` instead renders the same
sample count once untimed first (twice the CPU), so nothing is subtracted.

The scene, as lumo-core/src/scene.rs `Scene::single_sphere` builds it:
  - unit sphere at the origin;
  - pinhole camera at (0, 0, 4) looking at the origin, up +Y, vertical field
    of view 35°, square image (`--size`, default 96);
  - each pixel box-filtered (lumo averages its sub-pixel samples per pixel:
    Mitsuba's `box` filter of radius 0.5 is the same);
  - lit only by the equirect environment, visible as the background
    (hide_emitters false);
  - `path` integrator, max_depth 2 = direct lighting only (emitter sampling +
    BSDF sampling, combined by MIS, as lumo's `--mode reference`); on one
    convex sphere no ray can hit the object twice, so nothing is cut off.
"""

import argparse
import json
import os
import sys
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", required=True, help="equirect map (.hdr/.exr), lumo's orientation")
    p.add_argument("--material", choices=["lambert", "mirror", "ggx"], default="lambert")
    p.add_argument("--alpha", type=float, default=0.2, help="GGX alpha (not perceptual roughness) for --material ggx")
    p.add_argument("--spp", type=int, default=1024)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--size", type=int, default=96, help="image width = height")
    p.add_argument("--output", default="mitsuba.exr", help="linear RGB EXR")
    p.add_argument("--variant", default="llvm_ad_rgb", help="e.g. llvm_ad_rgb (default) or scalar_rgb")
    p.add_argument("--max-depth", type=int, default=2, help="2: direct lighting (lumo's reference)")
    p.add_argument("--warmup", choices=["tiny", "full"], default="tiny",
                   help="tiny: 1-spp warm-up, compile time subtracted; full: untimed render at --spp first")
    p.add_argument("--threads", type=int, default=0, help="Dr.Jit worker threads (0: Dr.Jit's default, all cores)")
    return p.parse_args()


# lumo's metal presets (lumo-core/src/material/mod.rs, Preset::material):
# silver base_color = Schlick F0 = (0.972, 0.960, 0.915), metallic 1.
SILVER_F0 = [0.972, 0.960, 0.915]


def bsdf_dict(args):
    if args.material == "lambert":
        # lumo: base_color 0.8, metallic 0, specular 0 -> f = 0.8/pi.
        return {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}}
    # Metals: material "none" makes Mitsuba's conductor Fresnel term 1 (a
    # perfect reflector), scaled by specular_reflectance = lumo's F0. That is
    # a constant F = F0, not lumo's Schlick F0 + (1 - F0)(1 - v.h)^5: the two
    # differ only near grazing v.h: for silver's blue F0 0.915, Schlick is
    # 9 % higher at v.h = 0, 1.6 % at v.h = 0.3, < 0.3 % above v.h = 0.5
    # (red and green less), i.e. only at the sphere's rim.
    metal = {"material": "none", "specular_reflectance": {"type": "rgb", "value": SILVER_F0}}
    if args.material == "mirror":
        return {"type": "conductor", **metal}
    # GGX with alpha as given (Mitsuba's `alpha` is GGX alpha: lumo's TOML
    # `alpha = A`, perceptual roughness sqrt(A)). Mitsuba's microfacet model
    # uses the separable Smith G1(wi) G1(wo) and samples visible normals.
    return {"type": "roughconductor", "distribution": "ggx", "alpha": args.alpha, **metal}


def scene_dict(mi, args):
    T = mi.ScalarTransform4f
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": args.max_depth, "hide_emitters": False},
        "sensor": {
            "type": "perspective",
            "fov": 35.0,
            "fov_axis": "y",  # lumo's vfov_deg; the image is square anyway
            "near_clip": 1e-3,
            "far_clip": 1e4,
            "to_world": T().look_at(origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0]),
            "sampler": {"type": "multijitter", "sample_count": args.spp, "seed": args.seed},
            "film": {
                "type": "hdrfilm",
                "width": args.size,
                "height": args.size,
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
                "component_format": "float32",
            },
        },
        # Orientation. lumo (environment/equirect.rs dir_to_uv):
        #     u = 0.5 + atan2(d.x, -d.z) / 2pi,   v = acos(d.y) / pi,  v = 0 the top row,
        # so the image centre (u = 0.5) is -Z and u = 0 / 1 is +Z.
        # Mitsuba (emitters/envmap.cpp eval / pdf_direction), in emitter space:
        #     u = atan2(d.x, -d.z) / 2pi (wrapped to [0, 1)),  v = acos(d.y) / pi, v = 0 the top row,
        # so Mitsuba's image centre is +Z and its left edge -Z: the same
        # mapping shifted by half a turn in u. A rotation of 180 deg about +Y,
        # d_local = (-x, y, -z), gives atan2(-x, z) = atan2(x, -z) + pi, i.e.
        # u_mitsuba(d_local) = u_lumo(d). v is unchanged (rotation about Y).
        # (Mitsuba also puts row 0 / row H-1 exactly on the poles, v = j/(H-1),
        # where lumo-style texel centres sit at (j + 0.5)/H: a sub-texel
        # vertical stretch, < 0.18 deg at 512 rows, and bilinear lookups.)
        # Checked: a map whose texels hold (R, G) = (u, v) renders, at every
        # background pixel, the (u, v) that lumo's dir_to_uv gives for the
        # pixel's ray (u to 1e-4; v to 4e-4, the j/(H-1) stretch), and a
        # mirror sphere's reflections agree the same way.
        "env": {
            "type": "envmap",
            "filename": os.path.abspath(args.env),
            "to_world": T().rotate(axis=[0, 1, 0], angle=180.0),
        },
        "sphere": {"type": "sphere", "center": [0, 0, 0], "radius": 1.0, "bsdf": bsdf_dict(args)},
    }


def jit_seconds(dr, history):
    """Seconds of code generation + backend compile in a kernel history."""
    s = 0.0
    for k in history:
        s += k.get("codegen_time", 0.0) + k.get("backend_time", 0.0)
    return s / 1000.0  # Dr.Jit reports milliseconds


def main():
    args = parse_args()
    if args.spp < 1 or args.size < 1:
        sys.exit("sphere.py: --spp and --size must be >= 1")
    if not os.path.exists(args.env):
        sys.exit(f"sphere.py: {args.env}: no such file")
    if args.variant.startswith("llvm") and not os.environ.get("DRJIT_LIBLLVM_PATH"):
        # install.sh unpacks libLLVM into <venv>/llvm: use it when it is there.
        import glob

        found = sorted(f for f in glob.glob(os.path.join(sys.prefix, "llvm", "**", "libLLVM*.so*"), recursive=True)
                       if os.path.isfile(f) and not os.path.islink(f))
        if found:
            os.environ["DRJIT_LIBLLVM_PATH"] = found[0]
        else:
            print("sphere.py: warning: DRJIT_LIBLLVM_PATH is not set (see bench/mitsuba/install.sh)", file=sys.stderr)

    import drjit as dr
    import mitsuba as mi

    mi.set_variant(args.variant)
    # Mitsuba's log goes to stdout by default: send it to stderr so that
    # stdout holds only the JSON line.
    class StderrAppender(mi.Appender):
        def append(self, level, text):
            print(text, file=sys.stderr)

        def log_progress(self, *a, **k):
            pass

    logger = mi.logger() if hasattr(mi, "logger") else mi.Thread.thread().logger()
    logger.clear_appenders()
    logger.add_appender(StderrAppender())
    if args.threads > 0:
        dr.set_thread_count(args.threads)
    jit = args.variant.startswith(("llvm", "cuda"))

    def render(spp, seed):
        img = mi.render(scene, spp=spp, seed=seed)
        if jit:
            dr.eval(img)
            dr.sync_thread()
        return img

    t_load = time.perf_counter()
    scene = mi.load_dict(scene_dict(mi, args))
    t_load = time.perf_counter() - t_load

    # Warm-up, untimed, with another seed than the timed render.
    render(args.spp if args.warmup == "full" else 1, args.seed + 1)

    if jit:
        dr.set_flag(dr.JitFlag.KernelHistory, True)
        dr.kernel_history()  # clear
    load_avg = os.getloadavg()[0]
    c0, t0 = time.process_time(), time.perf_counter()
    img = render(args.spp, args.seed)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    # multijitter rounds the count to a near-square grid a x b (8192 -> 8280;
    # squares such as 1024, 4096, 16384 stay): report what it really took.
    spp_used = int(scene.sensors()[0].sampler().sample_count())
    compile_s = jit_seconds(dr, dr.kernel_history()) if jit else 0.0

    out = os.path.abspath(args.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    mi.Bitmap(img).write(out)

    print(json.dumps({
        "mitsuba": mi.__version__,
        "variant": mi.variant(),
        "seconds": round(wall - compile_s, 4),
        "spp": spp_used,
        "seed": args.seed,
        "output": out,
        "wall_seconds": round(wall, 4),
        "jit_seconds": round(compile_s, 4),
        "load_seconds": round(t_load, 4),
        "cpu_seconds": round(cpu, 3),  # all threads of this process in the timed render (incl. JIT)
        "spp_requested": args.spp,
        "loadavg_1min": round(load_avg, 2),  # the machine's load before the timed render
        "warmup": args.warmup,
        "threads": dr.thread_count(),
        "material": args.material,
        "alpha": args.alpha if args.material == "ggx" else None,
        "size": args.size,
        "env": os.path.abspath(args.env),
        "drjit": dr.__version__,
    }))


if __name__ == "__main__":
    main()
