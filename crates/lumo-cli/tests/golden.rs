//! The refactor guard: a fixed set of commands — `render` in every mode on
//! the CPU and the GPU, `bake` on both, a render from the baked file, and
//! `furnace` — whose outputs are held to what they were when this test was
//! recorded (before the application layer of issue 10 was built).
//!
//! - CPU outputs are held **bit-identical**: the hash of every EXR's decoded
//!   pixels (the f32 bits, so a change of the EXR encoder's framing does not
//!   count), of every KTX2, `.sh.json` and stdout byte for byte.
//! - GPU outputs run on whatever adapter the machine has (lavapipe in CI,
//!   whose JIT compiles for the host CPU, so fused multiply-adds can differ
//!   between machines): their hash is compared first, and where it differs
//!   the image is compared with the recorded one, relative RMSE ≤ 1e-5 —
//!   a thousand times below the smallest change any estimator fix makes
//!   (the GPU/CPU agreement itself is 1e-3) but above f32 rounding.
//!   Measured after issue 10 moved the shading pass's twins into library
//!   modules (camera.wgsl, scene.wgsl, mask.wgsl, environment/importance.wgsl,
//!   estimate/reference.wgsl), on the recording machine's lavapipe: the
//!   reference and the bake bit-identical; mc 1.8e-8, progressive mc
//!   1.4e-9, prefiltered 3.4e-8 — the same arithmetic, which llvmpipe's
//!   JIT fuses into multiply-adds differently once it is spread over other
//!   functions.
//!
//! Re-recorded once since, on purpose: issue 11 made the CPU `reference`
//! a path tracer with visibility (shadow rays; at the default --bounces 1
//! a ray that leaves a surface and hits another object brings back
//! nothing). Only the two reference renders changed, measured against the
//! binary before it (f77771b) at 256 spp, where noise is small: the test
//! scene relative RMSE 1.04 %, mean bias −4.5 % (neighbours hide part of
//! the sky); `overlap` 57 %, bias −38 % (its spheres interpenetrate, and the
//! mirrors now show their neighbours, black at one bounce). The GPU
//! reference followed (shadow rays against every sphere, the same
//! transport): its recording moved by relative RMSE 8.7e-2 at 256 spp,
//! most of it the sun's glints whose samples visibility now removes (its
//! agreement with the CPU path tracer is tested in lumo-gpu/tests/
//! progressive.rs, 1.6 %). Every other output stayed as first recorded.
//!
//! Re-recorded a second time, on purpose: issue 11 gave every renderer one
//! sub-pixel plan (sample k of every pixel at lumo-core's
//! `subpixel_offset(k)`, Halton (3, 5) + ½, instead of per-pixel rotated
//! positions on the CPU and Halton frames on the GPU) and put the GPU's
//! mc and reference on lumo-cpu's sample plan (frame k = the CPU's sample
//! k), with the full-resolution equirect as the GPU's lod-0 radiance. Every
//! CPU render moved by its own noise (the test scene at 64 spp: relative
//! RMSE 11.5 % against f77771b's binary, where two seeds differ by 12.1 %
//! — both the sun's sub-pixel glints; median 0.016 %, bias +0.23 %;
//! prefiltered at 16 positions: 16.7 % from its 256-position limit, the old
//! rotated positions 14.2 %, biases +0.04 % and −0.14 %). The GPU
//! recordings now equal the CPU's render of the same command (64×48,
//! relative RMSE against `--device cpu`): mc at 4 spp 3.9 % (was 42 %; what
//! is left is filtered lookups of half floats at sun glints), reference at
//! 256 spp 0.14 % (was 89 %), prefiltered 0.12 % (was 68 %); progressive
//! (`--frames`, the real-time estimator) moved by the equirect lookups of
//! the sun.
//!
//! Re-recorded a third time, on purpose: issue 12's bright-source
//! extraction. The `prefiltered` renders and the bake changed, nothing else
//! (mc, reference, progressive, furnace bit-identical): the built-in sky's
//! sun is now a cap light shaded per sub-pixel sample with the full BRDF,
//! the SH and the chain's mips ≥ 1 hold the rest of the map (mip 0 the
//! whole map), the bake writes `sky.lights.json` and `sky.lights.gltf`
//! beside the bundle, and the specular chain is read in the lobe's
//! dominant direction. The measured effect is docs/accuracy.md's table
//! (one sphere per material under the eight CC0 maps against the
//! reference). The GPU's prefiltered frames now follow the CPU's plan too
//! (frame k = sub-pixel sample k and its cap sample; they used a new seed
//! per frame, which the split sum alone never read): the same command on
//! both devices, 128 × 64 `spheres`, relative RMSE 0.063 % (sky), 0.025 %
//! (studio.exr), 0.56 % (sunrise.exr).
//!
//! Re-recorded a fourth time, on purpose: issue 13's work on the
//! reference's variance. The environment strategy's density is now
//! proportional to the bilinear radiance (it was a piecewise-constant
//! texel density of 3×3-maximum weights), a near-delta lobe alone
//! (α ≤ 2·10⁻³ metal) takes both samples of its pair from the BRDF, and
//! each strategy's points come in a per-pixel random order (padding). Only
//! the two reference renders changed, on both devices (every other hash
//! and image as before); the test scene at 256 spp, 256×192, against the
//! binary before (0f64524), same seed: relative RMSE 41 %, bias −0.8 %,
//! where two seeds of the new binary differ by 53 % (bias +0.6 %) — the
//! sun's sub-pixel glints, now drawn in another order; the estimator's mean
//! agrees with Mitsuba 3 within 0.2 % on six one-sphere cases
//! (docs/benchmarks.md).
//!
//! `LUMO_UPDATE_GOLDEN=1 cargo test -p lumo-cli --test golden` records them
//! anew (tests/results/golden/): do so only for a change whose effect on
//! the images is intended, and say why in the commit.

mod common;

use common::{lumo, scratch};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/results/golden")
}

fn updating() -> bool {
    std::env::var_os("LUMO_UPDATE_GOLDEN").is_some_and(|v| v == "1")
}

/// FNV-1a, 64 bits: any change of an output changes it with overwhelming
/// probability (nobody is forging images here, so no cryptographic hash).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The hash of an output: an EXR's decoded pixels, any other file's bytes.
fn output_hash(path: &Path) -> u64 {
    if path.extension().is_some_and(|e| e == "exr") {
        let img = lumo_io::exr::read_exr(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut bytes = Vec::with_capacity(img.pixels.len() * 12 + 16);
        bytes.extend_from_slice(&(img.width as u64).to_le_bytes());
        bytes.extend_from_slice(&(img.height as u64).to_le_bytes());
        for p in &img.pixels {
            for c in p.to_array() {
                bytes.extend_from_slice(&c.to_bits().to_le_bytes());
            }
        }
        fnv1a(&bytes)
    } else {
        fnv1a(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
    }
}

/// One command and the files it writes (`-` is its stdout).
struct Case {
    name: &'static str,
    args: &'static [&'static str],
    outputs: &'static [&'static str],
}

const SIZE: [&str; 4] = ["--width", "64", "--height", "48"];

const CPU_CASES: &[Case] = &[
    Case {
        name: "render-mc",
        args: &["render", "--spp", "4", "-o", "mc.exr"],
        outputs: &["mc.exr"],
    },
    Case {
        name: "render-mc-options",
        args: &[
            "render",
            "--scene",
            "layered",
            "--diffuse-spp",
            "3",
            "--specular-spp",
            "5",
            "--cosine",
            "--no-filter",
            "--seed",
            "7",
            "--brdf",
            "frostbite",
            "--rotation",
            "35",
            "--intensity",
            "0.5",
            "-o",
            "layered.exr",
        ],
        outputs: &["layered.exr"],
    },
    Case {
        name: "render-reference",
        args: &["render", "--mode", "reference", "--spp", "16", "-o", "reference.exr"],
        outputs: &["reference.exr"],
    },
    Case {
        name: "render-reference-overlap",
        args: &[
            "render",
            "--scene",
            "overlap",
            "--mode",
            "reference",
            "--spp",
            "8",
            "--env",
            "axes",
            "-o",
            "overlap.exr",
        ],
        outputs: &["overlap.exr"],
    },
    Case {
        name: "render-prefiltered",
        args: &["render", "--mode", "prefiltered", "-o", "prefiltered.exr"],
        outputs: &["prefiltered.exr"],
    },
    Case {
        name: "render-prefiltered-multiscatter",
        args: &[
            "render",
            "--mode",
            "prefiltered",
            "--multiscatter",
            "--brdf",
            "ue4",
            "--spp",
            "4",
            "-o",
            "multiscatter.exr",
        ],
        outputs: &["multiscatter.exr"],
    },
    Case {
        name: "render-png-physical-camera",
        args: &[
            "render",
            "--spp",
            "2",
            "--aperture",
            "4",
            "--shutter",
            "0.002",
            "--iso",
            "200",
            "--tonemap",
            "agx",
            "-o",
            "camera.png",
        ],
        outputs: &["camera.png"],
    },
    Case {
        name: "bake",
        args: &[
            "bake",
            "sky",
            "-o",
            "sky.ktx2",
            "--size",
            "16",
            "--lut-size",
            "8",
            "--irradiance-cube",
            "--irradiance-size",
            "4",
            "--mapping",
            "filament",
            "--format",
            "rgb9e5",
        ],
        outputs: &[
            "sky.ktx2",
            "sky.sh.json",
            "sky.dfg.exr",
            "sky.irradiance.ktx2",
            "sky.lights.json",
            "sky.lights.gltf",
        ],
    },
    Case {
        name: "render-from-bake",
        args: &[
            "render",
            "--mode",
            "prefiltered",
            "--env",
            "sky.ktx2",
            "--spp",
            "4",
            "-o",
            "from-bake.exr",
        ],
        outputs: &["from-bake.exr"],
    },
    Case {
        name: "furnace",
        args: &["furnace", "--samples", "256", "--brdf", "tri-ace"],
        outputs: &["-"],
    },
];

const GPU_CASES: &[Case] = &[
    Case {
        name: "gpu-render-mc",
        args: &["render", "--device", "gpu", "--spp", "4", "-o", "gpu-mc.exr"],
        outputs: &["gpu-mc.exr"],
    },
    Case {
        name: "gpu-render-progressive",
        args: &[
            "render",
            "--device",
            "gpu",
            "--scene",
            "layered",
            "--spp",
            "2",
            "--frames",
            "4",
            "-o",
            "gpu-progressive.exr",
        ],
        outputs: &["gpu-progressive.exr"],
    },
    Case {
        name: "gpu-render-reference",
        args: &[
            "render",
            "--device",
            "gpu",
            "--mode",
            "reference",
            "--spp",
            "256",
            "-o",
            "gpu-reference.exr",
        ],
        outputs: &["gpu-reference.exr"],
    },
    Case {
        name: "gpu-render-prefiltered",
        args: &[
            "render",
            "--device",
            "gpu",
            "--mode",
            "prefiltered",
            "-o",
            "gpu-prefiltered.exr",
        ],
        outputs: &["gpu-prefiltered.exr"],
    },
    Case {
        name: "gpu-bake",
        args: &[
            "bake",
            "sky",
            "-o",
            "gpu-sky.ktx2",
            "--size",
            "16",
            "--lut-size",
            "8",
            "--device",
            "gpu",
        ],
        outputs: &["gpu-sky.ktx2"],
    },
];

/// Run `cases` in one folder; returns (case/output → hash) and the folder.
fn run_cases(name: &str, cases: &[Case]) -> (BTreeMap<String, u64>, PathBuf) {
    let d = scratch(name);
    let mut hashes = BTreeMap::new();
    for c in cases {
        let mut args: Vec<&str> = c.args.to_vec();
        if args[0] == "render" {
            args.extend(SIZE);
        }
        args.push("-q");
        if args[0] == "furnace" {
            args.pop();
        }
        let o = lumo(&d, &args);
        assert!(
            o.status.success(),
            "{}: lumo {} failed: {}",
            c.name,
            args.join(" "),
            String::from_utf8_lossy(&o.stderr)
        );
        for out in c.outputs {
            let h = if *out == "-" {
                fnv1a(&o.stdout)
            } else {
                output_hash(&d.join(out))
            };
            hashes.insert(format!("{}/{}", c.name, out), h);
        }
    }
    (hashes, d)
}

fn read_hashes(file: &str) -> BTreeMap<String, u64> {
    let path = golden_dir().join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (k, v) = l.split_once(' ').expect("'key hash' lines");
            (k.to_string(), u64::from_str_radix(v.trim(), 16).expect("hex hash"))
        })
        .collect()
}

fn write_hashes(file: &str, hashes: &BTreeMap<String, u64>) {
    std::fs::create_dir_all(golden_dir()).unwrap();
    let mut s = String::from("# case/output FNV-1a-64 (EXR: of the decoded f32 pixels); see tests/golden.rs\n");
    for (k, v) in hashes {
        s.push_str(&format!("{k} {v:016x}\n"));
    }
    std::fs::write(golden_dir().join(file), s).unwrap();
}

#[test]
fn cpu_outputs_are_bit_identical_to_the_recorded_ones() {
    let (hashes, _) = run_cases("cpu", CPU_CASES);
    if updating() {
        write_hashes("cpu.txt", &hashes);
        return;
    }
    let want = read_hashes("cpu.txt");
    let changed: Vec<&String> = want.keys().filter(|k| hashes.get(*k) != want.get(*k)).collect();
    assert_eq!(
        hashes.keys().collect::<Vec<_>>(),
        want.keys().collect::<Vec<_>>(),
        "the command set changed"
    );
    assert!(changed.is_empty(), "outputs changed: {changed:?}");
}

/// A GPU output against its recorded copy: the relative RMSE of the
/// decoded values (EXR pixels, KTX2 texels of every mip).
fn gpu_difference(got: &Path, want: &Path) -> f64 {
    let values = |p: &Path| -> Vec<f32> {
        if p.extension().is_some_and(|e| e == "exr") {
            let img = lumo_io::exr::read_exr(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            img.pixels.iter().flat_map(|v| v.to_array()).collect()
        } else {
            let (cube, _) = lumo_io::ktx2::read_ktx2_cube(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            cube.levels
                .iter()
                .flat_map(|l| l.faces.iter().flatten().flat_map(|v| v.to_array()))
                .collect()
        }
    };
    let (a, b) = (values(got), values(want));
    assert_eq!(a.len(), b.len(), "{}: size changed", got.display());
    let num: f64 = a.iter().zip(&b).map(|(x, y)| ((x - y) as f64).powi(2)).sum();
    let den: f64 = b.iter().map(|y| (*y as f64).powi(2)).sum();
    (num / den.max(f64::MIN_POSITIVE)).sqrt()
}

#[test]
fn gpu_outputs_equal_the_recorded_ones() {
    let (hashes, d) = run_cases("gpu", GPU_CASES);
    if updating() {
        write_hashes("gpu.txt", &hashes);
        for c in GPU_CASES {
            for out in c.outputs {
                std::fs::copy(d.join(out), golden_dir().join(out)).unwrap();
            }
        }
        return;
    }
    let want = read_hashes("gpu.txt");
    for c in GPU_CASES {
        for out in c.outputs {
            let key = format!("{}/{}", c.name, out);
            if hashes.get(&key) == want.get(&key) {
                continue;
            }
            let e = gpu_difference(&d.join(out), &golden_dir().join(out));
            eprintln!("{key}: not bit-identical to the recording (another adapter or CPU?); relative RMSE {e:.2e}");
            assert!(e <= 1e-5, "{key}: relative RMSE {e:.3e} against the recorded output");
        }
    }
}
