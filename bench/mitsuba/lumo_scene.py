#!/usr/bin/env python3
"""Write a lumo scene TOML equal to `Scene::single_sphere` (lumo-core
scene.rs: camera (0, 0, 4) -> origin, up +Y, vfov 35°, square image, one unit
sphere at the origin) under an equirect map, with the material sphere.py
renders on the Mitsuba side:

    python lumo_scene.py --env studio.exr --material ggx --alpha 0.2 -o s.toml
    lumo render --scene s.toml --mode reference --spp 1024 -o lumo.exr

Materials: lambert = base_color 0.8, metallic 0, specular 0 (pure Lambert);
mirror / ggx = preset "silver" (Schlick F0 (0.972, 0.960, 0.915)) at
alpha 0 / --alpha. `--shadowing smith-separable` makes lumo's G the separable
Smith GGX that Mitsuba's roughconductor uses (lumo's default for
brdf = "cook-torrance" is the Cook-Torrance V-cavity G).
"""

import argparse
import os


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", required=True)
    p.add_argument("--material", choices=["lambert", "mirror", "ggx"], default="lambert")
    p.add_argument("--alpha", type=float, default=0.2)
    p.add_argument("--shadowing", default=None, help="e.g. smith-separable (default: the brdf model's)")
    p.add_argument("--size", type=int, default=96)
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()

    if a.material == "lambert":
        mat = "base_color = 0.8\nmetallic = 0.0\nspecular = 0.0\n"
    else:
        alpha = 0.0 if a.material == "mirror" else a.alpha
        mat = f'preset = "silver"\nalpha = {alpha}\n'
    if a.shadowing and a.material != "lambert":
        mat += f'shadowing = "{a.shadowing}"\n'
    env = os.path.abspath(a.env).replace("\\", "/")
    toml = f"""# lumo Scene::single_sphere under {os.path.basename(env)} (bench/mitsuba/lumo_scene.py)
brdf = "cook-torrance"
[camera]
position = [0, 0, 4]
target = [0, 0, 0]
up = [0, 1, 0]
vfov = 35
[image]
width = {a.size}
height = {a.size}
[environment]
file = "{env}"
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "m"
[materials.m]
{mat}"""
    os.makedirs(os.path.dirname(os.path.abspath(a.output)), exist_ok=True)
    with open(a.output, "w") as f:
        f.write(toml)


if __name__ == "__main__":
    main()
