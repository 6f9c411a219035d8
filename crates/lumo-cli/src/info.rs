//! `lumo info FILE`: statistics of an environment map.

use clap::Args;
use lumo_core::color::luminance;
use lumo_core::environment::equirect::{uv_to_dir, Equirect};
use lumo_core::glam::Vec2;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// An .hdr or .exr environment map (equirectangular).
    pub file: PathBuf,
}

pub fn run(args: InfoArgs) -> Result<(), String> {
    let (img, bad) = lumo_io::output::read_environment_file(&args.file).map_err(|e| e.to_string())?;
    let eq = Equirect::new(img);
    let (w, h) = (eq.width(), eq.height());
    let mut min = f32::INFINITY;
    let mut max = f32::NEG_INFINITY;
    let mut sum = 0.0f64;
    let mut sum_sa = 0.0f64;
    let mut brightest = (0usize, 0usize);
    for y in 0..h {
        let sa = eq.texel_solid_angle(y) as f64;
        for x in 0..w {
            let l = luminance(eq.image().get(x, y));
            if l > max {
                max = l;
                brightest = (x, y);
            }
            min = min.min(l);
            sum += l as f64;
            sum_sa += l as f64 * sa;
        }
    }
    let n = (w * h) as f64;
    let uv = Vec2::new(
        (brightest.0 as f32 + 0.5) / w as f32,
        (brightest.1 as f32 + 0.5) / h as f32,
    );
    let d = uv_to_dir(uv);
    let elevation = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let azimuth = d.x.atan2(-d.z).to_degrees();
    crate::outln!("file            {}", args.file.display());
    crate::outln!(
        "size            {w} x {h} (equirectangular, aspect {:.3})",
        w as f32 / h as f32
    );
    crate::outln!("luminance min   {min:.6}");
    crate::outln!("luminance max   {max:.6}");
    crate::outln!(
        "luminance mean  {:.6} (per texel), {:.6} (solid-angle weighted)",
        sum / n,
        sum_sa / (4.0 * std::f64::consts::PI)
    );
    crate::outln!("bad texels      {bad} (NaN, Inf or negative; set to 0)");
    crate::outln!(
        "brightest       texel ({}, {}), direction ({:.4}, {:.4}, {:.4}), azimuth {azimuth:.1}° from -Z towards +X, elevation {elevation:.1}°",
        brightest.0, brightest.1, d.x, d.y, d.z
    );
    match lumo_core::environment::sun::estimate_sun(&eq) {
        Some(sun) => {
            let d = sun.direction;
            let e = sun.irradiance;
            crate::outln!(
                "sun             direction ({:.4}, {:.4}, {:.4}), elevation {:.1}°, {} texels, radius {:.2}°",
                d.x,
                d.y,
                d.z,
                d.y.clamp(-1.0, 1.0).asin().to_degrees(),
                sun.texels,
                sun.angular_radius().to_degrees()
            );
            crate::outln!(
                "sun irradiance  ({:.4}, {:.4}, {:.4}) W/m² per pixel unit at normal incidence = {:.1} lux (683 lm/W · Y)",
                e.x,
                e.y,
                e.z,
                lumo_core::units::to_photometric(e)
            );
        }
        None => crate::outln!("sun             none found (no compact region far brighter than the sky)"),
    }
    if w != 2 * h {
        eprintln!(
            "lumo: warning: {}: aspect is not 2:1; lumo treats it as equirectangular",
            args.file.display()
        );
    }
    Ok(())
}
