#!/usr/bin/env python3
"""An independent mutation corpus through the CLI, as a user meets lumo.

Takes the seed inputs of fuzz/seeds (every format lumo reads), mutates
them — bit flips, truncations, splices of two seeds, extreme integers in
binary headers, extreme numbers in text, inserted and deleted runs — and
runs the command a user would run on each mutant:

  .hdr .exr          lumo info FILE, and lumo render --env FILE
  .ktx2 .ktx         lumo render --env FILE
  .sh.json           lumo render --env BUNDLE.ktx2 (the JSON beside it)
  .lights.json       the same
  .png               a scene whose roughness_mask is the PNG
  .toml              lumo render --scene FILE
  .gltf .glb         lumo render --scene FILE

Each run must: end within 10 s (else a hang), not panic (exit 101 or a
signal), and either succeed with a complete output file or fail with a
non-zero exit, an error on stderr and no output file. Prints one summary
line; exits non-zero if any run broke a rule. Independent of libFuzzer:
its own mutations, the real binary, the real file system.

  python3 fuzz/mutate_cli.py --runs 300 --lumo target/debug/lumo
"""
import argparse, os, random, shutil, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
EXTREME_INTS = [0, 1, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0xFFFF, 100000]
EXTREME_TEXT = [b"0", b"-1", b"4294967296", b"99999999999999999999", b"1e39", b"-1e39", b"nan", b"inf", b"-0", b"100000"]


def seeds(root):
    """(format folder, file name, bytes) of every seed."""
    out = []
    for fmt in sorted(os.listdir(root)):
        d = os.path.join(root, fmt)
        if not os.path.isdir(d):
            continue
        for name in sorted(os.listdir(d)):
            with open(os.path.join(d, name), "rb") as f:
                out.append((fmt, name, f.read()))
    return out


def mutate(rng, data, other, text):
    data = bytearray(data)
    kind = rng.choice(["flip", "truncate", "splice", "extreme", "insert", "delete", "flip"])
    if not data:
        kind = "insert"
    if kind == "flip":
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
    elif kind == "truncate":
        data = data[: rng.randrange(len(data))]
    elif kind == "splice":
        a, b = rng.randrange(len(data) + 1), rng.randrange(len(other) + 1)
        data = data[:a] + other[b:]
    elif kind == "extreme":
        if text:
            # Replace a number in the text with an extreme one.
            digits = [i for i, c in enumerate(data) if chr(c).isdigit()]
            if digits:
                i = rng.choice(digits)
                j = i
                while j < len(data) and (chr(data[j]).isdigit() or data[j] in b".eE-"):
                    j += 1
                data = data[:i] + rng.choice(EXTREME_TEXT) + data[j:]
        elif len(data) >= 4:
            i = rng.randrange(len(data) - 3)
            data[i:i + 4] = rng.choice(EXTREME_INTS).to_bytes(4, rng.choice(["little", "big"]))
    elif kind == "insert":
        i = rng.randrange(len(data) + 1)
        data = data[:i] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 64))) + data[i:]
    else:
        i = rng.randrange(len(data))
        data = data[:i] + data[i + rng.randint(1, 64):]
    return bytes(data), kind


def commands(fmt, name, work):
    """The user's commands for a mutant written under `work`; each yields
    (argv, output path or None)."""
    render = ["render", "--width", "16", "--height", "12", "--spp", "1", "-q"]
    if fmt in ("hdr", "exr"):
        f = f"in.{fmt}"
        return f, [(["info", f], None), (render + ["--env", f, "-o", "out.png"], "out.png")]
    if fmt in ("ktx2", "ktx1"):
        f = "in.ktx2" if fmt == "ktx2" else "in.ktx"
        return f, [(render + ["--env", f, "--mode", "prefiltered", "-o", "out.png"], "out.png")]
    if fmt == "sh_json":
        return "bundle.sh.json", [(render + ["--env", "bundle.ktx2", "--mode", "prefiltered", "-o", "out.png"], "out.png")]
    if fmt == "lights_json":
        return "bundle.lights.json", [(render + ["--env", "bundle.ktx2", "--mode", "prefiltered", "-o", "out.png"], "out.png")]
    if fmt == "png_mask":
        with open(os.path.join(work, "scene.toml"), "w") as s:
            s.write('[environment]\nbuiltin = "white"\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = "m"\n'
                    '[materials.m]\npreset = "gold"\nroughness_mask = "mask.png"\n')
        return "mask.png", [(render + ["--scene", "scene.toml", "-o", "out.png"], "out.png")]
    if fmt == "scene_toml":
        return "in.toml", [(render + ["--scene", "in.toml", "-o", "out.png"], "out.png")]
    if fmt == "gltf":
        f = "in.glb" if name.endswith(".glb") else "in.gltf"
        return f, [(render + ["--scene", f, "-o", "out.png"], "out.png")]
    return None, []


def complete(path):
    with open(path, "rb") as f:
        b = f.read()
    if path.endswith(".png"):
        return b.startswith(b"\x89PNG\r\n\x1a\n") and b.endswith(b"IEND\xaeB`\x82")
    return len(b) > 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--lumo", default=os.path.join(HERE, "..", "target", "debug", "lumo"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--keep", help="copy every failing mutant here")
    a = ap.parse_args()
    a.lumo = os.path.abspath(a.lumo)
    rng = random.Random(a.seed)
    corpus = seeds(os.path.join(HERE, "seeds"))
    bundle = os.path.join(HERE, "seeds", "ktx2", "bundle.ktx2")
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    counts = {"runs": 0, "refused": 0, "accepted": 0, "panic": 0, "hang": 0, "partial": 0, "zero_exit_failure": 0, "multi_line": 0}
    by_format = {}
    slowest = (0.0, "")
    failures = []
    t_start = time.time()
    for n in range(a.runs):
        fmt, name, data = corpus[n % len(corpus)]
        same = [d for f, _, d in corpus if f == fmt]
        text = fmt in ("scene_toml", "sh_json", "lights_json") or name.endswith(".gltf") or name.endswith(".hdr")
        mutant, kind = mutate(rng, data, rng.choice(same), text)
        work = tempfile.mkdtemp(prefix="lumo-mutate-")
        try:
            if fmt in ("sh_json", "lights_json"):
                shutil.copy(bundle, os.path.join(work, "bundle.ktx2"))
                for other in ("sh_json", "lights_json"):
                    src = os.path.join(HERE, "seeds", other, "bundle." + other.replace("_", "."))
                    if os.path.exists(src):
                        shutil.copy(src, os.path.join(work, os.path.basename(src)))
            fname, cmds = commands(fmt, name, work)
            if fname is None:
                continue
            with open(os.path.join(work, fname), "wb") as f:
                f.write(mutant)
            for argv, out in cmds:
                counts["runs"] += 1
                by_format[fmt] = by_format.get(fmt, 0) + 1
                t0 = time.time()
                try:
                    p = subprocess.run([a.lumo] + argv, cwd=work, env=env, capture_output=True, timeout=a.timeout, stdin=subprocess.DEVNULL)
                except subprocess.TimeoutExpired:
                    counts["hang"] += 1
                    failures.append(("hang", fmt, kind, argv, ""))
                    continue
                dt = time.time() - t0
                if dt > slowest[0]:
                    slowest = (dt, f"{fmt}/{kind}")
                err = p.stderr.decode(errors="replace")
                outp = os.path.join(work, out) if out else None
                if p.returncode == 101 or p.returncode < 0 or "panicked" in err:
                    counts["panic"] += 1
                    failures.append(("panic", fmt, kind, argv, err.strip()[-300:]))
                elif p.returncode == 0:
                    if outp and not (os.path.exists(outp) and complete(outp)):
                        counts["zero_exit_failure"] += 1
                        failures.append(("zero-exit, no complete output", fmt, kind, argv, err.strip()[-300:]))
                    else:
                        counts["accepted"] += 1
                else:
                    counts["refused"] += 1
                    lines = [l for l in err.splitlines() if l.strip() and not l.startswith("warning")]
                    if not lines:
                        counts["zero_exit_failure"] += 1
                        failures.append(("failed silently", fmt, kind, argv, ""))
                    elif len(lines) > 1:
                        counts["multi_line"] += 1
                        failures.append(("error over several lines", fmt, kind, argv, err.strip()[-300:]))
                    if outp and os.path.exists(outp):
                        counts["partial"] += 1
                        failures.append(("output left by a failed run", fmt, kind, argv, err.strip()[-300:]))
                    if any(f.startswith(".out.png.tmp") for f in os.listdir(work)):
                        counts["partial"] += 1
                        failures.append(("temporary left by a failed run", fmt, kind, argv, ""))
                if failures and a.keep and failures[-1][3] is argv:
                    os.makedirs(a.keep, exist_ok=True)
                    shutil.copy(os.path.join(work, fname), os.path.join(a.keep, f"{len(failures)}-{fmt}-{fname}"))
        finally:
            shutil.rmtree(work, ignore_errors=True)
    for what, fmt, kind, argv, err in failures[:20]:
        print(f"FAIL {what}: {fmt} ({kind}) lumo {' '.join(argv)}\n    {err}", file=sys.stderr)
    bad = counts["panic"] + counts["hang"] + counts["partial"] + counts["zero_exit_failure"] + counts["multi_line"]
    formats = ", ".join(f"{k} {v}" for k, v in sorted(by_format.items()))
    print(f"mutation: {counts['runs']} runs ({formats}) in {time.time() - t_start:.0f} s, slowest {slowest[0]:.1f} s ({slowest[1]}): "
          f"{counts['refused']} refused, {counts['accepted']} accepted; {counts['panic']} panics, {counts['hang']} hangs, "
          f"{counts['partial']} partial files, {counts['zero_exit_failure']} zero-exit or silent failures, "
          f"{counts['multi_line']} multi-line errors")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
