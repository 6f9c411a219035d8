//! `NAME.sh.json`: the nine SH coefficients `lumo bake` writes beside a
//! baked cube (Ramamoorthi & Hanrahan 2001; order and basis in
//! `lumo_core::bake::sh`).
//!
//! ```json
//! {
//!   "order": "Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22 (...)",
//!   "radiance": [[r, g, b], ... nine ...],
//!   "irradiance_over_pi": [[r, g, b], ... nine ...],
//!   "roughness_mapping": "...",
//!   "mip_roughness": [0, 0.125, ...]
//! }
//! ```
//!
//! `radiance` holds L_lm = ∫ L Y_lm dω; `irradiance_over_pi` the same
//! pre-multiplied by Â_l/π (the form Filament's cmgen writes), for shaders
//! that evaluate Σ c_lm Y_lm(n) as the Lambertian radiance of white albedo.
//! Reading takes `radiance` only. Numbers are written with ten significant
//! digits, so f32 coefficients read back exactly.
//!
//! Reading parses with `serde_json` (strict RFC 8259, nesting bounded by
//! its recursion limit, the whole file by [`MAX_JSON_BYTES`]), then checks
//! the shape by hand so that each complaint names the entry at fault
//! (`radiance[8][1]`); a truncated or hand-edited file is one error line
//! naming the file, never a panic.
//!
//! Writing keeps a small explicit writer rather than `serde_json`'s pretty
//! printer: the layout (one `[r, g, b]` triple per line, `mip_roughness` on
//! one line) and the number forms (`{:.9e}` for coefficients, the shortest
//! round-trip decimal for roughness, e.g. `0` not `0.0`) are what `lumo
//! bake` has always written, and its golden test hashes the file, while
//! `serde_json` would put every number on its own line and write `0.0`
//! and `1e-7`. `serde_json` still escapes the one free-form string.

use std::path::Path;

use glam::Vec3;
use lumo_core::bake::sh::Sh9;
use serde_json::Value;

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};

/// Largest SH JSON read (lumo's are ~2 KB).
pub use crate::limits::MAX_JSON_BYTES;

/// The `order` line: which coefficient is which.
const ORDER: &str = "Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22 (x, y, z = lumo's axes, +Y up)";

/// The JSON text of `sh` (and the chain's roughness per mip, for people
/// reading the file).
pub fn encode_sh_json(sh: &Sh9, roughness_mapping: &str, mip_roughness: &[f32]) -> String {
    let rows = |c: &[Vec3; 9]| {
        c.iter()
            .map(|v| format!("[{:.9e}, {:.9e}, {:.9e}]", v.x, v.y, v.z))
            .collect::<Vec<_>>()
            .join(",\n    ")
    };
    let roughness = mip_roughness
        .iter()
        .map(|r| format!("{r}"))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "{{\n  \"order\": {},\n  \"radiance\": [\n    {}\n  ],\n  \"irradiance_over_pi\": [\n    {}\n  ],\n  \
         \"roughness_mapping\": {},\n  \"mip_roughness\": [{roughness}]\n}}\n",
        json_string(ORDER),
        rows(&sh.coeffs),
        rows(&sh.irradiance_over_pi().coeffs),
        json_string(roughness_mapping),
    )
}

/// `s` as a JSON string literal, quotes included.
fn json_string(s: &str) -> String {
    Value::from(s).to_string()
}

/// Write `NAME.sh.json` atomically (see [`encode_sh_json`]).
pub fn write_sh_json(path: &Path, sh: &Sh9, roughness_mapping: &str, mip_roughness: &[f32]) -> Result<(), IoError> {
    write_atomic(path, encode_sh_json(sh, roughness_mapping, mip_roughness).as_bytes())
}

/// Read the `radiance` coefficients of a `NAME.sh.json`.
pub fn read_sh_json(path: &Path) -> Result<Sh9, IoError> {
    let bytes = read_file(path)?;
    decode_sh_json(&bytes).map_err(|m| IoError::new(path, m))
}

/// Decode the `radiance` coefficients from JSON bytes.
pub fn decode_sh_json(bytes: &[u8]) -> Result<Sh9, String> {
    if bytes.len() > MAX_JSON_BYTES {
        return Err(format!(
            "SH JSON of {} bytes is implausibly large (at most {MAX_JSON_BYTES})",
            bytes.len()
        ));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| "SH JSON is not UTF-8".to_string())?;
    let value: Value = serde_json::from_str(text).map_err(|e| malformed(&e))?;
    let Value::Object(fields) = value else {
        return Err("SH JSON: the top level is not an object".into());
    };
    let Some(radiance) = fields.get("radiance") else {
        return Err("SH JSON has no \"radiance\" array".into());
    };
    let Value::Array(rows) = radiance else {
        return Err("SH JSON: \"radiance\" is not an array".into());
    };
    if rows.len() != 9 {
        return Err(format!(
            "SH JSON: \"radiance\" has {} coefficients, expected 9",
            rows.len()
        ));
    }
    let mut coeffs = [Vec3::ZERO; 9];
    for (i, row) in rows.iter().enumerate() {
        let rgb = match row {
            Value::Array(c) if c.len() == 3 => c,
            _ => return Err(format!("SH JSON: radiance[{i}] is not an [r, g, b] triple")),
        };
        let mut v = [0.0f32; 3];
        for (k, c) in rgb.iter().enumerate() {
            match c.as_f64() {
                Some(x) if x.is_finite() && x.abs() <= f32::MAX as f64 => v[k] = x as f32,
                _ => return Err(format!("SH JSON: radiance[{i}][{k}] is not a finite number")),
            }
        }
        coeffs[i] = Vec3::from_array(v);
    }
    Ok(Sh9 { coeffs })
}

/// serde_json's complaint as one line: where, what, and a hint when the
/// text simply stops.
fn malformed(e: &serde_json::Error) -> String {
    let full = e.to_string();
    // serde_json appends " at line L column C" when it knows the position;
    // put the position first, in the words of lumo's other readers.
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let what = full.strip_suffix(&suffix).unwrap_or(&full);
    let hint = if e.is_eof() { " (truncated?)" } else { "" };
    format!(
        "SH JSON is malformed at line {}, column {}: {what}{hint}",
        e.line(),
        e.column()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh() -> Sh9 {
        Sh9 {
            coeffs: std::array::from_fn(|i| {
                Vec3::new(i as f32 * 0.1 + 1e-7, -(i as f32) * 3.3e-3, 1.0 / (i + 1) as f32)
            }),
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sh();
        let text = encode_sh_json(&s, "mip m of 9 holds \"m/8\"", &[0.0, 0.125, 1.0]);
        let back = decode_sh_json(text.as_bytes()).unwrap();
        // Ten significant digits hold every f32 exactly (nine suffice).
        assert_eq!(back, s);
    }

    /// f32 → "{:.9e}" → serde_json's f64 → f32 is the identity, across the
    /// whole range (subnormals, the extremes, both signs).
    #[test]
    fn every_kind_of_f32_round_trips() {
        let mut values = vec![
            0.0,
            -0.0,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            f32::from_bits(0x007F_FFFF),
            1.0,
            0.1,
            1.0 / 3.0,
            std::f32::consts::PI,
        ];
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        while values.len() < 9 * 3 * 400 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f32::from_bits((x >> 32) as u32);
            if v.is_finite() {
                values.push(v);
            }
        }
        for chunk in values.chunks_exact(27) {
            let s = Sh9 {
                coeffs: std::array::from_fn(|i| Vec3::from_slice(&chunk[3 * i..3 * i + 3])),
            };
            let back = decode_sh_json(encode_sh_json(&s, "m/8", &[0.0, 1.0]).as_bytes()).unwrap();
            for (a, b) in s.coeffs.iter().zip(back.coeffs) {
                for (p, q) in a.to_array().into_iter().zip(b.to_array()) {
                    assert_eq!(p.to_bits(), q.to_bits(), "{p:e} read back as {q:e}");
                }
            }
        }
    }

    /// The exact text `lumo bake` has always written (its golden test
    /// hashes the file).
    #[test]
    fn layout_is_unchanged() {
        let s = Sh9 {
            coeffs: std::array::from_fn(|i| Vec3::new(i as f32, 0.5, -1.0 / 1_048_576.0)),
        };
        let text = encode_sh_json(&s, "mip m of 3 holds \"m/2\" \\", &[0.0, 0.5, 1.0]);
        let over_pi = s.irradiance_over_pi();
        let mut want = String::from(
            "{\n  \"order\": \"Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22 (x, y, z = lumo's axes, +Y up)\",\n  \
             \"radiance\": [\n",
        );
        for (i, row) in (0..9)
            .map(|i| format!("{i}.000000000e0, 5.000000000e-1, -9.536743164e-7"))
            .enumerate()
        {
            want += &format!("    [{row}]{}\n", if i < 8 { "," } else { "" });
        }
        want += "  ],\n  \"irradiance_over_pi\": [\n";
        for (i, v) in over_pi.coeffs.iter().enumerate() {
            want += &format!(
                "    [{:.9e}, {:.9e}, {:.9e}]{}\n",
                v.x,
                v.y,
                v.z,
                if i < 8 { "," } else { "" }
            );
        }
        want += "  ],\n  \"roughness_mapping\": \"mip m of 3 holds \\\"m/2\\\" \\\\\",\n  \
                 \"mip_roughness\": [0, 0.5, 1]\n}\n";
        assert_eq!(text, want);
    }

    #[test]
    fn malformed_files_are_one_clear_error() {
        let text = encode_sh_json(&sh(), "m/8", &[0.0, 1.0]);
        for cut in [0, 1, 10, text.len() / 2, text.len() - 3] {
            let e = decode_sh_json(&text.as_bytes()[..cut]).unwrap_err();
            assert!(e.contains("SH JSON") && e.contains("truncated"), "{e}");
        }
        let cases: [(&str, &str); 8] = [
            ("[1, 2]", "not an object"),
            ("{\"order\": 1}", "no \"radiance\""),
            ("{\"radiance\": 3}", "not an array"),
            ("{\"radiance\": [[1, 2, 3]]}", "has 1 coefficients"),
            (
                "{\"radiance\": [[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2]]}",
                "radiance[8]",
            ),
            (
                "{\"radiance\": [[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,\"x\",3]]}",
                "radiance[8][1]",
            ),
            (
                "{\"radiance\": [[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,1e300,3]]}",
                "finite",
            ),
            ("{\"a\": +1}", "malformed at line 1"),
        ];
        for (json, needle) in cases {
            let e = decode_sh_json(json.as_bytes()).unwrap_err();
            assert!(e.contains(needle), "{json}: {e}");
            assert!(!e.contains('\n'));
        }
        // Beyond f64: serde_json's own words.
        let huge = "{\"radiance\": [[1e999,2,3]]}";
        assert!(decode_sh_json(huge.as_bytes()).unwrap_err().contains("out of range"));
        let deep = "[".repeat(1000);
        assert!(decode_sh_json(deep.as_bytes()).unwrap_err().contains("recursion limit"));
        assert!(decode_sh_json(&[0xff, 0xfe]).unwrap_err().contains("UTF-8"));
        assert!(decode_sh_json(b"{} x").unwrap_err().contains("trailing characters"));
        let big = vec![b' '; MAX_JSON_BYTES + 1];
        assert!(decode_sh_json(&big).unwrap_err().contains("implausibly large"));
    }

    #[test]
    fn reader_takes_standard_json() {
        // Extra fields, any order, escapes, nested values: only "radiance" counts.
        let text = r#" {"a": [true, false, null, -1.5e2, "x\"\u0041\n"], "b": {},
            "radiance": [[1,2,3],[4,5,6],[7,8,9],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[-1.5e2, 0.25, 1E1]]} "#;
        let s = decode_sh_json(text.as_bytes()).unwrap();
        assert_eq!(s.coeffs[1], Vec3::new(4.0, 5.0, 6.0));
        assert_eq!(s.coeffs[8], Vec3::new(-150.0, 0.25, 10.0));
    }
}
