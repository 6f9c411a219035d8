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
//! The reader is a small, strict JSON parser (RFC 8259 values; depth and
//! size bounded), so a truncated or hand-edited file is one error line
//! naming the file, never a panic.

use std::path::Path;

use glam::Vec3;
use lumo_core::bake::sh::Sh9;

use crate::error::{read_file, IoError};
use crate::output::write_atomic;

/// The JSON text of `sh` (and the chain's roughness per mip, for people
/// reading the file).
pub fn encode_sh_json(sh: &Sh9, roughness_mapping: &str, mip_roughness: &[f32]) -> String {
    let fmt = |c: &[Vec3; 9]| {
        c.iter()
            .map(|v| format!("[{:.9e}, {:.9e}, {:.9e}]", v.x, v.y, v.z))
            .collect::<Vec<_>>()
            .join(",\n    ")
    };
    let over_pi = sh.irradiance_over_pi();
    let escaped = roughness_mapping.replace('\\', "\\\\").replace('"', "\\\"");
    format!(
        "{{\n  \"order\": \"Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22 (x, y, z = lumo's axes, +Y up)\",\n  \
         \"radiance\": [\n    {}\n  ],\n  \"irradiance_over_pi\": [\n    {}\n  ],\n  \
         \"roughness_mapping\": \"{escaped}\",\n  \"mip_roughness\": [{}]\n}}\n",
        fmt(&sh.coeffs),
        fmt(&over_pi.coeffs),
        mip_roughness
            .iter()
            .map(|r| format!("{r}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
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
    let value = Parser::new(text).document()?;
    let Json::Object(fields) = value else {
        return Err("SH JSON: the top level is not an object".into());
    };
    let Some((_, radiance)) = fields.iter().find(|(k, _)| k == "radiance") else {
        return Err("SH JSON has no \"radiance\" array".into());
    };
    let Json::Array(rows) = radiance else {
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
            Json::Array(c) if c.len() == 3 => c,
            _ => return Err(format!("SH JSON: radiance[{i}] is not an [r, g, b] triple")),
        };
        let mut v = [0.0f32; 3];
        for (k, c) in rgb.iter().enumerate() {
            match c {
                Json::Number(x) if x.is_finite() && x.abs() <= f32::MAX as f64 => v[k] = *x as f32,
                _ => return Err(format!("SH JSON: radiance[{i}][{k}] is not a finite number")),
            }
        }
        coeffs[i] = Vec3::from_array(v);
    }
    Ok(Sh9 { coeffs })
}

/// Largest SH JSON read (lumo's are ~2 KB).
const MAX_JSON_BYTES: usize = 1 << 20;
/// Deepest nesting accepted (lumo's files nest 3 deep).
const MAX_DEPTH: usize = 32;

#[derive(Clone, Debug, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

struct Parser<'a> {
    s: &'a [u8],
    at: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        Parser {
            s: text.as_bytes(),
            at: 0,
        }
    }

    fn err(&self, what: &str) -> String {
        // Line of the offending byte, for a hand-edited file.
        let line = 1 + self.s[..self.at.min(self.s.len())]
            .iter()
            .filter(|&&c| c == b'\n')
            .count();
        format!("SH JSON is malformed at line {line}: {what}")
    }

    fn ws(&mut self) {
        while self.at < self.s.len() && matches!(self.s[self.at], b' ' | b'\t' | b'\n' | b'\r') {
            self.at += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.at).copied()
    }

    fn document(mut self) -> Result<Json, String> {
        let v = self.value(0)?;
        self.ws();
        if self.at != self.s.len() {
            return Err(self.err("text after the end of the document"));
        }
        Ok(v)
    }

    fn literal(&mut self, word: &str, v: Json) -> Result<Json, String> {
        if self.s[self.at..].starts_with(word.as_bytes()) {
            self.at += word.len();
            Ok(v)
        } else {
            Err(self.err("unexpected character"))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Json, String> {
        if depth > MAX_DEPTH {
            return Err(self.err("nested too deeply"));
        }
        self.ws();
        match self.peek() {
            None => Err(self.err("unexpected end of file (truncated?)")),
            Some(b'{') => {
                self.at += 1;
                let mut fields = Vec::new();
                self.ws();
                if self.peek() == Some(b'}') {
                    self.at += 1;
                    return Ok(Json::Object(fields));
                }
                loop {
                    self.ws();
                    let key = self.string()?;
                    self.ws();
                    if self.peek() != Some(b':') {
                        return Err(self.err("expected ':' after an object key"));
                    }
                    self.at += 1;
                    let v = self.value(depth + 1)?;
                    fields.push((key, v));
                    self.ws();
                    match self.peek() {
                        Some(b',') => self.at += 1,
                        Some(b'}') => {
                            self.at += 1;
                            return Ok(Json::Object(fields));
                        }
                        None => return Err(self.err("unexpected end of file inside an object (truncated?)")),
                        _ => return Err(self.err("expected ',' or '}' in an object")),
                    }
                }
            }
            Some(b'[') => {
                self.at += 1;
                let mut items = Vec::new();
                self.ws();
                if self.peek() == Some(b']') {
                    self.at += 1;
                    return Ok(Json::Array(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    self.ws();
                    match self.peek() {
                        Some(b',') => self.at += 1,
                        Some(b']') => {
                            self.at += 1;
                            return Ok(Json::Array(items));
                        }
                        None => return Err(self.err("unexpected end of file inside an array (truncated?)")),
                        _ => return Err(self.err("expected ',' or ']' in an array")),
                    }
                }
            }
            Some(b'"') => Ok(Json::String(self.string()?)),
            Some(b't') => self.literal("true", Json::Bool(true)),
            Some(b'f') => self.literal("false", Json::Bool(false)),
            Some(b'n') => self.literal("null", Json::Null),
            Some(c) if c == b'-' || c.is_ascii_digit() => self.number(),
            Some(_) => Err(self.err("unexpected character")),
        }
    }

    fn number(&mut self) -> Result<Json, String> {
        let start = self.at;
        while self
            .peek()
            .is_some_and(|c| c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E'))
        {
            self.at += 1;
        }
        let text = std::str::from_utf8(&self.s[start..self.at]).map_err(|_| self.err("bad number"))?;
        // JSON numbers are a subset of what f64's parser takes; reject the
        // extras it would accept ("inf", "nan" cannot reach here; a leading
        // '+' or '.' can).
        if text.starts_with(['+', '.']) || text.ends_with('.') {
            return Err(self.err(&format!("bad number '{text}'")));
        }
        text.parse::<f64>()
            .map(Json::Number)
            .map_err(|_| self.err(&format!("bad number '{text}'")))
    }

    fn string(&mut self) -> Result<String, String> {
        if self.peek() != Some(b'"') {
            return Err(self.err("expected a string"));
        }
        self.at += 1;
        let mut out = Vec::new();
        loop {
            match self.peek() {
                None => return Err(self.err("unexpected end of file inside a string (truncated?)")),
                Some(b'"') => {
                    self.at += 1;
                    return String::from_utf8(out).map_err(|_| self.err("string is not UTF-8"));
                }
                Some(b'\\') => {
                    let Some(&e) = self.s.get(self.at + 1) else {
                        return Err(self.err("unexpected end of file inside a string (truncated?)"));
                    };
                    self.at += 2;
                    match e {
                        b'"' | b'\\' | b'/' => out.push(e),
                        b'n' => out.push(b'\n'),
                        b't' => out.push(b'\t'),
                        b'r' => out.push(b'\r'),
                        b'b' => out.push(8),
                        b'f' => out.push(12),
                        b'u' => {
                            let hex = self
                                .s
                                .get(self.at..self.at + 4)
                                .ok_or_else(|| self.err("short \\u escape"))?;
                            let code = std::str::from_utf8(hex)
                                .ok()
                                .and_then(|h| u32::from_str_radix(h, 16).ok())
                                .ok_or_else(|| self.err("bad \\u escape"))?;
                            self.at += 4;
                            // Surrogate pairs are not needed for SH files: any
                            // lone surrogate becomes U+FFFD.
                            let ch = char::from_u32(code).unwrap_or('\u{FFFD}');
                            let mut buf = [0u8; 4];
                            out.extend_from_slice(ch.encode_utf8(&mut buf).as_bytes());
                        }
                        _ => return Err(self.err("bad escape in a string")),
                    }
                }
                Some(c) if c < 0x20 => return Err(self.err("control character in a string")),
                Some(c) => {
                    out.push(c);
                    self.at += 1;
                }
            }
        }
    }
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

    #[test]
    fn malformed_files_are_one_clear_error() {
        let text = encode_sh_json(&sh(), "m/8", &[0.0, 1.0]);
        for cut in [0, 1, 10, text.len() / 2, text.len() - 3] {
            let e = decode_sh_json(&text.as_bytes()[..cut]).unwrap_err();
            assert!(e.contains("SH JSON"), "{e}");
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
                "{\"radiance\": [[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,2,3],[1,1e999,3]]}",
                "finite",
            ),
            ("{\"a\": +1}", "malformed"),
        ];
        for (json, needle) in cases {
            let e = decode_sh_json(json.as_bytes()).unwrap_err();
            assert!(e.contains(needle), "{json}: {e}");
            assert!(!e.contains('\n'));
        }
        let deep = "[".repeat(100);
        assert!(decode_sh_json(deep.as_bytes()).unwrap_err().contains("deeply"));
        assert!(decode_sh_json(&[0xff, 0xfe]).unwrap_err().contains("UTF-8"));
        assert!(decode_sh_json(b"{} x").unwrap_err().contains("after the end"));
    }

    #[test]
    fn parser_takes_standard_json() {
        let v = Parser::new(r#" {"a": [true, false, null, -1.5e2, "x\"\u0041\n"], "b": {}} "#)
            .document()
            .unwrap();
        assert_eq!(
            v,
            Json::Object(vec![
                (
                    "a".into(),
                    Json::Array(vec![
                        Json::Bool(true),
                        Json::Bool(false),
                        Json::Null,
                        Json::Number(-150.0),
                        Json::String("x\"A\n".into())
                    ])
                ),
                ("b".into(), Json::Object(vec![]))
            ])
        );
    }
}
