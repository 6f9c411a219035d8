#!/usr/bin/env python3
"""Write the hand-made seed inputs of fuzz/seeds (small on purpose: the
fuzzer mutates them millions of times). Formats written here by the
specifications, not by lumo, so the seeds also test lumo's readers against
independent writers: Radiance RGBE (flat, old-style and new-style RLE),
PNG (gray 8/16, RGBA, palette), glTF (JSON with data: URIs, and GLB).
The bundle formats (KTX2, KTX1, .sh.json, .lights.json) are tiny outputs
of `lumo bake` (seeds/ktx2/bundle.ktx2 is also the bundle mutate_cli.py
renders with; its .sh.json and .lights.json are the JSON seeds):

  lumo bake sky --size 4 --samples 4 --lut-size 4 -o bundle.ktx2
  lumo bake white --size 4 --samples 4 --lut-size 4 --format rgb9e5 --zstd 3 --no-extract -o rgb9e5_zstd.ktx2
  lumo bake axes ... --format b10g11r11 --zstd 0 ... -o b10g11r11.ktx2
  lumo bake axes ... --format rgba32f --zstd 1 ... -o rgba32f_zstd.ktx2
  lumo bake sky ... --format rgba16f --zstd 19 ... -o rgba16f_zstd.ktx2
  lumo bake axes --size 8 --samples 4 --target bevy -o bevy   (both .ktx2)
  lumo bake axes --size 8 --samples 4 --target bevy --format bc6h -o bevy   (both .ktx2)
  lumo bake sky --size 8 --samples 4 --lut-size 4 --format bc6h --no-extract -o bc6h.ktx2
  lumo bake axes --size 16 --samples 4 --target filament -o fil  (axes_ibl.ktx, axes_skybox.ktx)
"""
import base64, json, os, struct, sys, zlib

here = os.path.dirname(os.path.abspath(__file__))
seeds = os.path.join(here, "seeds")


def put(target, name, data):
    os.makedirs(os.path.join(seeds, target), exist_ok=True)
    with open(os.path.join(seeds, target, name), "wb") as f:
        f.write(data)


# --- Radiance HDR
def rgbe(r, g, b):
    v = max(r, g, b)
    if v < 1e-32:
        return bytes(4)
    import math
    m, e = math.frexp(v)
    s = m * 256.0 / v
    return bytes([int(r * s), int(g * s), int(b * s), e + 128])


w, h = 8, 4
pix = [rgbe(0.1 * x, 0.2 * y, 1.5, ) for y in range(h) for x in range(w)]
head = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y %d +X %d\n" % (h, w)
put("hdr", "flat.hdr", head + b"".join(pix))
# New-style RLE: each scanline 2 2 hi lo, then per channel runs.
lines = []
for y in range(h):
    row = pix[y * w:(y + 1) * w]
    line = bytes([2, 2, w >> 8, w & 255])
    for c in range(4):
        vals = bytes(p[c] for p in row)
        # one run of the first value (4), then a literal of the rest
        line += bytes([128 + 4, vals[0]]) + bytes([w - 4]) + vals[4:]
    lines.append(line)
put("hdr", "rle.hdr", b"#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + b"".join(lines))
# Old-style RLE (1 1 1 n repeats the previous pixel) and another orientation.
old = pix[0] + bytes([1, 1, 1, 7]) + b"".join(pix[8:])
put("hdr", "old_rle.hdr", b"#?RADIANCE\nCOLORCORR=1 1 1\n\n+Y %d -X %d\n" % (h, w) + old)


# --- PNG
def png(width, height, color_type, bit_depth, rows, plte=None):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + r for r in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0))
    if plte:
        out += chunk(b"PLTE", plte)
    return out + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


put("png_mask", "gray8.png", png(4, 4, 0, 8, [bytes([x * 60 + y for x in range(4)]) for y in range(4)]))
put("png_mask", "gray16.png", png(3, 2, 0, 16, [b"".join(struct.pack(">H", x * 20000 + y) for x in range(3)) for y in range(2)]))
put("png_mask", "rgba8.png", png(2, 2, 6, 8, [bytes([255, 0, 0, 128, 0, 255, 0, 255]), bytes([0, 0, 255, 0, 9, 9, 9, 9])]))
put("png_mask", "palette.png", png(2, 2, 3, 8, [bytes([0, 1]), bytes([1, 0])], plte=bytes([0, 0, 0, 255, 255, 255])))
tex = png(2, 2, 6, 8, [bytes([255, 255, 255, 255, 128, 128, 128, 255]), bytes([0, 0, 0, 255, 255, 0, 0, 255])])
put("hdr", "bad_not_hdr.png", tex)


# --- glTF: one textured, indexed triangle pair; JSON with data URIs and GLB.
pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
nrm = struct.pack("<12f", *([0, 0, 1] * 4))
uv = struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
blob = pos + nrm + uv + idx


def doc(buffer_uri, image):
    d = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "children": [1], "translation": [0, 0, -1]}, {"mesh": 0, "scale": [2, 2, 2], "camera": 0}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{
            "pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.2, 1], "baseColorTexture": {"index": 0}, "roughnessFactor": 0.4},
            "normalTexture": {"index": 0, "scale": 0.5},
            "alphaMode": "MASK",
            "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0}},
        }],
        "extensionsUsed": ["KHR_materials_clearcoat"],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 33648, "wrapT": 33071}],
        "images": [image],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12},
        ],
        "buffers": [{"byteLength": len(blob)} | ({"uri": buffer_uri} if buffer_uri else {})],
    }
    return d


data_uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
img_uri = {"uri": "data:image/png;base64," + base64.b64encode(tex).decode()}
put("gltf", "triangles.gltf", json.dumps(doc(data_uri, img_uri)).encode())
# GLB: the image in a buffer view after the geometry.
g = doc(None, {"bufferView": 4, "mimeType": "image/png"})
bin_ = blob + b"\0" * (-len(blob) % 4)
g["bufferViews"].append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(tex)})
bin_ += tex + b"\0" * (-len(tex) % 4)
g["buffers"][0]["byteLength"] = len(bin_)
js = json.dumps(g).encode()
js += b" " * (-len(js) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bin_))
glb += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_
put("gltf", "triangles.glb", glb)
# Strips and fans, no normals (area-weighted), no indices.
s = doc(data_uri, img_uri)
s["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 5}, {"attributes": {"POSITION": 0}, "mode": 6}, {"attributes": {"POSITION": 0}, "mode": 1}]}]
s["materials"] = []
put("gltf", "strips.gltf", json.dumps(s).encode())
print("seeds written under", seeds)
