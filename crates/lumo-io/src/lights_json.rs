//! The extracted bright sources `lumo bake` writes beside a bake (issue 12):
//! `NAME.lights.json`, lumo's own (read back by `lumo render --mode
//! prefiltered --env NAME.ktx2`), and `NAME.lights.gltf`, the same lights as
//! glTF 2.0 `KHR_lights_punctual` directional lights for any glTF consumer.
//!
//! ```json
//! {
//!   "generator": "lumo",
//!   "convention": "...",
//!   "energy_fraction": 0.59,
//!   "lights": [
//!     { "direction": [x, y, z], "solid_angle": 6.8e-5, "angular_radius_deg": 0.27,
//!       "radiance": [r, g, b], "irradiance": [r, g, b] }
//!   ]
//! }
//! ```
//!
//! `direction` points from the scene towards the light, in the map's
//! environment frame (lumo's: +Y up, the equirect's centre at −Z);
//! `radiance` is uniform over the cap (the map's units), `irradiance` what
//! it delivers on a plane facing it, L π sin²θ. The SH and the cube's mips
//! ≥ 1 of the same bake hold the map *without* these lights; mip 0
//! (roughness 0) holds the whole map, so that a mirror sees the sources'
//! true shapes. A consumer adds each light's diffuse in full and its
//! specular reflection weighted by min(λ, 1), λ the chain's fractional mip
//! of the lobe (lumo's `PrefilteredIbl::lobe_weights`).
//!
//! In the glTF file each light is a node rotated so that its −Z (the
//! direction KHR_lights_punctual's directional light shines along) is
//! −direction, with `intensity` × `color` = the irradiance per channel
//! (`color` normalised to a largest channel of 1): in lux when the map's
//! values are cd/m² (the map's units otherwise).

use std::path::Path;

use glam::{Quat, Vec3};
use lumo_core::estimate::caps::CapLight;
use serde_json::{json, Value};

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};

/// Largest lights JSON read (lumo writes at most a few KB).
pub use crate::limits::MAX_JSON_BYTES;

/// At most this many lights are read (lumo extracts at most 16).
pub use crate::limits::MAX_LIGHTS;

const CONVENTION: &str = "direction: unit vector towards the light in the environment frame (+Y up, \
                          equirect centre at -Z); radiance uniform over the cap of solid_angle sr; \
                          irradiance = radiance * pi * sin^2(angular radius) on a plane facing it. The \
                          bake's SH and its cube's mips 1.. hold the map without these lights, mip 0 (roughness \
                          0) the whole map: add a light's specular reflection weighted by min(lod, 1), lod \
                          the chain's fractional mip of the lobe, and its diffuse in full.";

fn v3(v: Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// The text of `NAME.lights.json`.
pub fn encode_lights_json(lights: &[CapLight], energy_fraction: f32) -> String {
    let entries: Vec<Value> = lights
        .iter()
        .map(|c| {
            json!({
                "direction": v3(c.direction),
                "solid_angle": c.solid_angle(),
                "angular_radius_deg": c.angular_radius().to_degrees(),
                "radiance": v3(c.radiance),
                "irradiance": v3(c.irradiance()),
            })
        })
        .collect();
    let doc = json!({
        "generator": "lumo",
        "convention": CONVENTION,
        "energy_fraction": energy_fraction,
        "lights": entries,
    });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

/// The text of `NAME.lights.gltf`: a scene of one node per light with
/// KHR_lights_punctual directional lights (see the module).
pub fn encode_lights_gltf(lights: &[CapLight]) -> String {
    let mut defs = Vec::new();
    let mut nodes = Vec::new();
    for (i, c) in lights.iter().enumerate() {
        let e = c.irradiance();
        let peak = e.max_element();
        let color = if peak > 0.0 { e / peak } else { Vec3::ONE };
        defs.push(json!({
            "type": "directional",
            "name": format!("lumo_extracted_{i}"),
            "color": v3(color),
            "intensity": peak,
        }));
        // Node −Z → −direction, i.e. +Z → direction.
        let q = Quat::from_rotation_arc(Vec3::Z, c.direction.normalize());
        nodes.push(json!({
            "name": format!("lumo_extracted_{i}"),
            "rotation": [q.x, q.y, q.z, q.w],
            "extensions": { "KHR_lights_punctual": { "light": i } },
        }));
    }
    let doc = json!({
        "asset": { "version": "2.0", "generator": "lumo bake (extracted bright sources)" },
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": defs } },
        "scene": 0,
        "scenes": [ { "nodes": (0..lights.len()).collect::<Vec<_>>() } ],
        "nodes": nodes,
    });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

/// Write `NAME.lights.json` and `NAME.lights.gltf` atomically.
pub fn write_lights(
    json_path: &Path,
    gltf_path: &Path,
    lights: &[CapLight],
    energy_fraction: f32,
) -> Result<(), IoError> {
    write_atomic(json_path, encode_lights_json(lights, energy_fraction).as_bytes())?;
    write_atomic(gltf_path, encode_lights_gltf(lights).as_bytes())
}

/// Read the lights of a `NAME.lights.json`.
pub fn read_lights_json(path: &Path) -> Result<Vec<CapLight>, IoError> {
    let bytes = read_file(path)?;
    decode_lights_json(&bytes).map_err(|m| IoError::new(path, m))
}

/// Decode the lights from JSON bytes (each complaint names the entry).
pub fn decode_lights_json(bytes: &[u8]) -> Result<Vec<CapLight>, String> {
    if bytes.len() > MAX_JSON_BYTES {
        return Err(format!(
            "lights JSON of {} bytes is implausibly large (at most {MAX_JSON_BYTES})",
            bytes.len()
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "lights JSON is not UTF-8".to_string())?;
    let value: Value = serde_json::from_str(text).map_err(|e| format!("lights JSON is malformed: {e}"))?;
    let Some(Value::Array(items)) = value.get("lights") else {
        return Err("lights JSON has no \"lights\" array".into());
    };
    if items.len() > MAX_LIGHTS {
        return Err(format!(
            "lights JSON holds {} lights (at most {MAX_LIGHTS})",
            items.len()
        ));
    }
    let triple = |i: usize, item: &Value, key: &str| -> Result<Vec3, String> {
        let bad = || format!("lights JSON: lights[{i}].{key} is not a triple of finite numbers");
        let Some(Value::Array(c)) = item.get(key) else {
            return Err(bad());
        };
        if c.len() != 3 {
            return Err(bad());
        }
        let mut v = [0.0f32; 3];
        for (k, x) in c.iter().enumerate() {
            match x.as_f64() {
                Some(x) if x.is_finite() && x.abs() <= f32::MAX as f64 => v[k] = x as f32,
                _ => return Err(bad()),
            }
        }
        Ok(Vec3::from_array(v))
    };
    let mut lights = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let direction = triple(i, item, "direction")?;
        if direction.length() <= 1e-6 {
            return Err(format!("lights JSON: lights[{i}].direction is zero"));
        }
        let radiance = triple(i, item, "radiance")?;
        if radiance.min_element() < 0.0 {
            return Err(format!("lights JSON: lights[{i}].radiance is negative"));
        }
        let omega = match item.get("solid_angle").and_then(Value::as_f64) {
            Some(x) if x > 0.0 && x <= 4.0 * std::f64::consts::PI => x as f32,
            _ => {
                return Err(format!(
                    "lights JSON: lights[{i}].solid_angle is not a number in (0, 4π]"
                ))
            }
        };
        lights.push(CapLight::new(direction, omega, radiance));
    }
    Ok(lights)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caps() -> Vec<CapLight> {
        vec![
            CapLight::new(Vec3::new(0.3, 0.7, -0.6), 6.8e-5, Vec3::new(4.0e4, 3.5e4, 3.0e4)),
            CapLight::new(Vec3::new(-1.0, 0.1, 0.0), 0.02, Vec3::splat(50.0)),
        ]
    }

    #[test]
    fn round_trip_keeps_every_light() {
        let text = encode_lights_json(&caps(), 0.6);
        let back = decode_lights_json(text.as_bytes()).expect("reads back");
        assert_eq!(back.len(), 2);
        for (a, b) in back.iter().zip(caps()) {
            assert!((a.direction - b.direction).length() < 1e-6);
            assert!((a.solid_angle() / b.solid_angle() - 1.0).abs() < 1e-6);
            assert!(((a.radiance - b.radiance) / b.radiance).abs().max_element() < 1e-6);
        }
    }

    #[test]
    fn the_gltf_lights_point_along_minus_direction_with_the_irradiance() {
        let text = encode_lights_gltf(&caps());
        let doc: Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(doc["extensionsUsed"][0], "KHR_lights_punctual");
        for (i, c) in caps().iter().enumerate() {
            let r = &doc["nodes"][i]["rotation"];
            let q = Quat::from_xyzw(
                r[0].as_f64().unwrap() as f32,
                r[1].as_f64().unwrap() as f32,
                r[2].as_f64().unwrap() as f32,
                r[3].as_f64().unwrap() as f32,
            );
            // The light shines along the node's −Z: away from the light.
            assert!((q * Vec3::NEG_Z + c.direction).length() < 1e-5);
            let l = &doc["extensions"]["KHR_lights_punctual"]["lights"][i];
            assert_eq!(l["type"], "directional");
            let k = l["intensity"].as_f64().unwrap() as f32;
            let col: Vec<f32> = (0..3).map(|j| l["color"][j].as_f64().unwrap() as f32).collect();
            let e = c.irradiance();
            for j in 0..3 {
                assert!((k * col[j] / e[j] - 1.0).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn bad_files_name_the_entry() {
        for (text, want) in [
            ("{", "malformed"),
            ("{}", "no \"lights\""),
            (
                r#"{"lights":[{"direction":[0,0,0],"radiance":[1,1,1],"solid_angle":0.1}]}"#,
                "lights[0].direction is zero",
            ),
            (
                r#"{"lights":[{"direction":[0,1,0],"radiance":[1,-1,1],"solid_angle":0.1}]}"#,
                "negative",
            ),
            (
                r#"{"lights":[{"direction":[0,1,0],"radiance":[1,1,1],"solid_angle":20}]}"#,
                "solid_angle",
            ),
            (
                r#"{"lights":[{"direction":[0,1],"radiance":[1,1,1],"solid_angle":0.1}]}"#,
                "lights[0].direction",
            ),
        ] {
            let e = decode_lights_json(text.as_bytes()).unwrap_err();
            assert!(e.contains(want), "{text}: {e}");
        }
    }
}
