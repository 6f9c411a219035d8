//! Environment maps: the direction convention, cube faces (Vulkan order and
//! table), equirect → cube resampling, box mips, seamless lookups, rotation
//! and the filtered-lookup level of detail.

use lumo_core::environment::builtin::{builtin_image, rasterize};
use lumo_core::environment::cube::{dir_to_face, face_dir, CubeMap};
use lumo_core::environment::equirect::{dir_to_uv, uv_to_dir, Equirect};
use lumo_core::environment::Environment;
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::image::Image;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn equirect_convention() {
    // The image centre is −Z, u grows towards +X, v = 0 is the zenith.
    let c = dir_to_uv(-Vec3::Z);
    assert!((c - Vec2::new(0.5, 0.5)).length() < 1e-5, "{c}");
    assert!((dir_to_uv(Vec3::X).x - 0.75).abs() < 1e-5);
    assert!((dir_to_uv(-Vec3::X).x - 0.25).abs() < 1e-5);
    let z = dir_to_uv(Vec3::Z).x;
    assert!(!(1e-5..=1.0 - 1e-5).contains(&z), "+Z sits on the seam, u = {z}");
    assert!(dir_to_uv(Vec3::Y).y < 1e-5);
    assert!((dir_to_uv(-Vec3::Y).y - 1.0).abs() < 1e-5);
    // Round trip over the sphere.
    for i in 0..64 {
        for j in 1..32 {
            let uv = Vec2::new((i as f32 + 0.5) / 64.0, j as f32 / 32.0);
            let d = uv_to_dir(uv);
            assert!((d.length() - 1.0).abs() < 1e-5);
            let back = dir_to_uv(d);
            assert!((back - uv).length() < 2e-5, "{uv} -> {d} -> {back}");
        }
    }
}

#[test]
fn equirect_texels_sit_at_their_centres() {
    // Texel (x, y) at ((x + ½)/W, (y + ½)/H): a lookup there returns it exactly.
    let mut img = Image::filled(8, 4, Vec3::ZERO);
    for y in 0..4 {
        for x in 0..8 {
            img.set(x, y, Vec3::new(x as f32, y as f32, 1.0));
        }
    }
    let eq = Equirect::new(img);
    for y in 0..4 {
        for x in 0..8 {
            let uv = Vec2::new((x as f32 + 0.5) / 8.0, (y as f32 + 0.5) / 4.0);
            assert!(close(eq.bilinear(uv), Vec3::new(x as f32, y as f32, 1.0), 1e-5));
        }
    }
    // Wrap in u: u = 0 is halfway between the last and the first column.
    assert!(close(
        eq.bilinear(Vec2::new(0.0, 0.125)),
        Vec3::new(3.5, 0.0, 1.0),
        1e-5
    ));
    // Clamp in v: above the first row's centre it is the first row.
    assert!(close(
        eq.bilinear(Vec2::new(0.5625, 0.0)),
        Vec3::new(4.0, 0.0, 1.0),
        1e-5
    ));
}

#[test]
fn cube_faces_follow_the_vulkan_table() {
    // Face centres in KTX2 order +X, −X, +Y, −Y, +Z, −Z.
    let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    for (f, a) in axes.iter().enumerate() {
        assert!(close(face_dir(f, 0.0, 0.0), *a, 0.0), "face {f}");
        let (face, st) = dir_to_face(*a);
        assert_eq!(face, f);
        assert!((st - Vec2::splat(0.5)).length() < 1e-6);
    }
    // Spot checks of (sc, tc): on +X, s grows towards −Z and t towards −Y;
    // on +Y, s towards +X and t towards +Z; on −Z, s towards −X.
    assert!(close(
        face_dir(0, 1.0, 0.0).normalize(),
        Vec3::new(1.0, 0.0, -1.0).normalize(),
        1e-6
    ));
    assert!(close(
        face_dir(0, 0.0, 1.0).normalize(),
        Vec3::new(1.0, -1.0, 0.0).normalize(),
        1e-6
    ));
    assert!(close(
        face_dir(2, 1.0, 1.0).normalize(),
        Vec3::new(1.0, 1.0, 1.0).normalize(),
        1e-6
    ));
    assert!(close(
        face_dir(5, 1.0, 0.0).normalize(),
        Vec3::new(-1.0, 0.0, -1.0).normalize(),
        1e-6
    ));
    // Round trip through every face.
    for f in 0..6 {
        for i in 0..9 {
            for j in 0..9 {
                let (s, t) = (0.05 + 0.1 * i as f32, 0.05 + 0.1 * j as f32);
                let d = face_dir(f, 2.0 * s - 1.0, 2.0 * t - 1.0);
                let (face, st) = dir_to_face(d);
                assert_eq!(face, f);
                assert!((st - Vec2::new(s, t)).length() < 1e-5);
            }
        }
    }
}

#[test]
fn constant_maps_stay_constant_through_cube_and_mips() {
    let eq = Equirect::new(Image::filled(64, 32, Vec3::new(0.25, 0.5, 2.0)));
    let cube = CubeMap::from_equirect(&eq, 16);
    assert_eq!(cube.mip_count(), 5); // 16, 8, 4, 2, 1
    for level in &cube.levels {
        for face in &level.faces {
            for t in face {
                assert!(close(*t, Vec3::new(0.25, 0.5, 2.0), 1e-5));
            }
        }
    }
    for i in 0..200 {
        let d = uv_to_dir(Vec2::new(i as f32 / 200.0, (i * 7 % 200) as f32 / 200.0));
        assert!(close(
            cube.trilinear(d, i as f32 / 50.0),
            Vec3::new(0.25, 0.5, 2.0),
            1e-5
        ));
    }
}

#[test]
fn mips_are_2x2_box_filters() {
    let eq = Equirect::new(builtin_image("axes").unwrap());
    let cube = CubeMap::from_equirect(&eq, 32);
    for l in 1..cube.mip_count() {
        let (fine, coarse) = (&cube.levels[l - 1], &cube.levels[l]);
        for f in 0..6 {
            for y in 0..coarse.size {
                for x in 0..coarse.size {
                    let at = |xx: usize, yy: usize| fine.faces[f][yy * fine.size + xx];
                    let mean =
                        (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1))
                            * 0.25;
                    assert!(close(coarse.faces[f][y * coarse.size + x], mean, 1e-6));
                }
            }
        }
    }
}

#[test]
fn cube_matches_the_analytic_map_and_is_seamless() {
    // L(d) = ½ + ½ d is linear: its box filter over a texel is its value at
    // the texel's centroid, close to the texel centre's direction.
    let eq = Equirect::new(rasterize(1024, 2, |d| Vec3::splat(0.5) + 0.5 * d));
    let cube = CubeMap::from_equirect(&eq, 64);
    let mut worst = 0.0f32;
    for i in 0..4000 {
        let d = uv_to_dir(Vec2::new((i as f32 * 0.618_034) % 1.0, (i as f32 + 0.5) / 4000.0));
        let want = Vec3::splat(0.5) + 0.5 * d;
        worst = worst.max((cube.bilinear(d, 0) - want).abs().max_element());
    }
    // One level-0 texel spans up to 2/64 of a face (~1.8°): a texel-scale
    // interpolation error of a linear function is far below that.
    assert!(worst < 4e-3, "cube vs analytic: {worst}");
    // Walk across every face edge in tiny steps: consecutive lookups change
    // by no more than the function itself does over the step (no seam).
    for level in [0usize, 3, 5] {
        let n = cube.levels[level].size as f32;
        for f in 0..6 {
            for edge in 0..4 {
                let mut prev: Option<Vec3> = None;
                for k in 0..200 {
                    // From the face centre out past the edge into the neighbour.
                    let s = k as f32 / 200.0 * 1.4;
                    let (sc, tc) = match edge {
                        0 => (s, 0.1),
                        1 => (-s, -0.2),
                        2 => (0.3, s),
                        _ => (-0.15, -s),
                    };
                    let d = face_dir(f, sc, tc).normalize();
                    let v = cube.bilinear(d, level);
                    if let Some(p) = prev {
                        // Step of at most 0.0073 rad: the analytic map moves
                        // ≤ 0.004; allow the coarse level's texel gradient.
                        let tol = 0.01 + 2.0 / n;
                        assert!(
                            (v - p).abs().max_element() < tol,
                            "level {level} face {f} edge {edge} step {k}: {p} -> {v}"
                        );
                    }
                    prev = Some(v);
                }
            }
        }
    }
}

#[test]
fn rotation_moves_features_counter_clockwise_seen_from_above() {
    let img = builtin_image("axes").unwrap();
    let plain = Environment::from_equirect(img.clone(), 0.0, 1.0);
    let turned = Environment::from_equirect(img, 90.0, 2.0);
    // R_y(90°) maps +X to −Z (counter-clockwise seen from +Y): what the plain
    // map shows at +X, the turned one shows at −Z, times the intensity.
    let a = plain.radiance(Vec3::X);
    let b = turned.radiance(-Vec3::Z);
    assert!(close(a * 2.0, b, 1e-3), "{a} {b}");
    for i in 0..100 {
        let d = uv_to_dir(Vec2::new(i as f32 / 100.0, 0.1 + 0.8 * ((i * 37) % 100) as f32 / 100.0));
        let w = turned.to_world(d);
        assert!(close(plain.radiance(d) * 2.0, turned.radiance(w), 1e-3));
        assert!(close(turned.to_env(w), d, 1e-6));
    }
}

#[test]
fn filtered_lod_follows_krivanek_colbert() {
    let env = Environment::from_equirect(Image::filled(256, 128, Vec3::ONE), 0.0, 1.0);
    let omega_p = env.cube.texel_solid_angle();
    // Ω_s = Ω_p → lod = ½ log2(1) + 1 = 1; each factor 4 in Ω_s adds one level.
    let n = 16;
    let pdf_equal = 1.0 / (n as f32 * omega_p);
    assert!((env.filtered_lod(pdf_equal, n) - 1.0).abs() < 1e-3);
    assert!((env.filtered_lod(pdf_equal / 4.0, n) - 2.0).abs() < 1e-3);
    assert!((env.filtered_lod(pdf_equal / 64.0, n) - 4.0).abs() < 1e-3);
    // A very peaked pdf reads the finest level.
    assert_eq!(env.filtered_lod(1e9, n), 0.0);
}

/// Largest error of level-`level` lookups exactly on face edges (their
/// middle halves, away from the corners, where three faces meet and no
/// bilinear footprint exists) against the analytic map L(d) = ½ + ½d.
fn edge_error(cube: &CubeMap, level: usize) -> f32 {
    let mut worst = 0.0f32;
    for f in 0..6 {
        for k in 0..64 {
            let t = -0.5 + k as f32 / 63.0;
            for (sc, tc) in [(1.0, t), (-1.0, t), (t, 1.0), (t, -1.0)] {
                let d = face_dir(f, sc, tc).normalize();
                let want = Vec3::splat(0.5) + 0.5 * d;
                worst = worst.max((cube.bilinear(d, level) - want).abs().max_element());
            }
        }
    }
    worst
}

#[test]
fn lookups_on_face_edges_blend_both_faces() {
    // On an edge, a seamless lookup interpolates between the texels on both
    // sides, so a linear map is reproduced as well as inside a face. A
    // clamp-to-edge lookup returns the edge texel, half a texel off.
    // Measured: seamless 4.7e-5 (level 0, 64²) and 7.5e-4 (level 2, 16²),
    // as inside a face; clamp-to-edge 3.0e-3 and 1.25e-2, which these
    // bounds reject.
    let eq = Equirect::new(rasterize(1024, 2, |d| Vec3::splat(0.5) + 0.5 * d));
    let cube = CubeMap::from_equirect(&eq, 64);
    let e0 = edge_error(&cube, 0);
    let e2 = edge_error(&cube, 2);
    assert!(e0 < 5e-4, "level 0 edge error {e0}");
    assert!(e2 < 3e-3, "level 2 edge error {e2}");
}
