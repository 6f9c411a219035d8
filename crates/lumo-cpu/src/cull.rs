//! Per-tile culling: which spheres can a tile's rays hit?
//!
//! A tile's rays all leave the camera origin inside a cone (axis through the
//! tile centre, half-angle to its farthest corner); a sphere seen from the
//! origin fills a cone of half-angle asin(r/dist). The sphere can be hit
//! only if the angle between the axes is at most the sum of the half-angles.
//! Conservative, so images are unchanged; it turns 64 ray-sphere tests per
//! sample into the one or two that matter.

use lumo_core::camera::CameraRays;
use lumo_core::glam::Vec3;
use lumo_core::scene::Scene;

/// Indices of the spheres a ray through pixel region [x0, x1) × [y0, y1) may hit.
pub fn tile_candidates(scene: &Scene, rays: &CameraRays, x0: usize, y0: usize, x1: usize, y1: usize) -> Vec<usize> {
    let all: Vec<usize> = (0..scene.spheres.len()).collect();
    let mut out = Vec::new();
    region_candidates(scene, rays, (x0, y0, x1, y1), &all, |i| out.push(i));
    out
}

/// Whether any of `from` may be hit by a ray through the region.
pub fn region_may_hit(scene: &Scene, rays: &CameraRays, region: (usize, usize, usize, usize), from: &[usize]) -> bool {
    let mut any = false;
    region_candidates(scene, rays, region, from, |_| any = true);
    any
}

/// Calls `found` for each of `from` whose cone overlaps the region's cone.
fn region_candidates(
    scene: &Scene,
    rays: &CameraRays,
    (x0, y0, x1, y1): (usize, usize, usize, usize),
    from: &[usize],
    mut found: impl FnMut(usize),
) {
    if from.is_empty() {
        return;
    }
    let o = rays.origin();
    let (fx0, fy0, fx1, fy1) = (x0 as f32, y0 as f32, x1 as f32, y1 as f32);
    let axis = rays.direction(0.5 * (fx0 + fx1), 0.5 * (fy0 + fy1));
    let corners = [(fx0, fy0), (fx1, fy0), (fx0, fy1), (fx1, fy1)];
    let cos_tile = corners
        .iter()
        .map(|&(x, y)| rays.direction(x, y).dot(axis))
        .fold(1.0f32, f32::min)
        .clamp(-1.0, 1.0);
    // A little slack for rounding.
    let tile_angle = cos_tile.acos() + 1e-3;
    for &i in from {
        let s = &scene.spheres[i];
        let to = s.center - o;
        let dist = to.length();
        // The camera inside or on a sphere: any ray may hit it.
        let hit = dist <= s.radius * 1.0001 || {
            let sphere_angle = (s.radius / dist).clamp(0.0, 1.0).asin();
            let between = (to / dist).dot(axis).clamp(-1.0, 1.0).acos();
            between <= tile_angle + sphere_angle
        };
        if hit {
            found(i);
        }
    }
}

/// Nearest hit among `candidates` (same result as `Scene::intersect` for any
/// ray inside the tile's cone).
#[inline]
pub fn intersect(scene: &Scene, candidates: &[usize], o: Vec3, d: Vec3) -> Option<lumo_core::scene::Hit> {
    scene.intersect_among(candidates.iter().copied(), o, d)
}
