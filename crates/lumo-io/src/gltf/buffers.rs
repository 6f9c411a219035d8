//! A glTF file's buffers, fetched and checked before anything is read from
//! them: the GLB's BIN chunk, `data:` URIs (base64) and files beside the
//! model (percent-decoded relative URIs). A buffer must hold at least the
//! `byteLength` it declares — a declared 2 GB buffer backed by 10 KB is an
//! error before any allocation of that size — and no buffer, nor their sum,
//! may exceed [`MAX_BUFFER_BYTES`].

use base64::Engine;
use std::path::Path;

/// Largest buffer (and sum of buffers) a model may have.
pub use crate::limits::MAX_INPUT_BYTES as MAX_BUFFER_BYTES;

/// The bytes of a `data:` URI's payload (base64), or why not.
pub fn decode_data_uri(uri: &str) -> Result<Vec<u8>, String> {
    let rest = uri.strip_prefix("data:").ok_or("not a data URI")?;
    let (header, payload) = rest.split_once(',').ok_or("data URI without a comma")?;
    if !header.ends_with(";base64") {
        return Err("data URI is not base64".into());
    }
    if payload.len() as u64 > MAX_BUFFER_BYTES / 3 * 4 {
        return Err("data URI is too large".into());
    }
    base64::engine::general_purpose::STANDARD
        .decode(payload.trim())
        .map_err(|e| format!("data URI is not valid base64: {e}"))
}

/// A URI's file beside the model (`base`: the model's folder): percent
/// decoding; absolute URIs with a scheme other than `file` are refused.
pub fn uri_path(uri: &str, base: &Path) -> Result<std::path::PathBuf, String> {
    if let Some((scheme, _)) = uri.split_once("://") {
        if scheme != "file" {
            return Err(format!("{scheme}:// URIs are not read (only files beside the model)"));
        }
    }
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| format!("URI '{uri}' is not valid UTF-8 once decoded"))?;
    let rel = decoded.strip_prefix("file://").unwrap_or(&decoded);
    Ok(base.join(rel))
}

pub use crate::limits::read_limited;

/// Every buffer of `doc`, each at least its declared length.
pub fn load(doc: &gltf::Document, blob: Option<Vec<u8>>, base: &Path) -> Result<Vec<Vec<u8>>, String> {
    let mut blob = blob;
    let mut total = 0u64;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let declared = b.length() as u64;
        if declared > MAX_BUFFER_BYTES {
            return Err(format!(
                "buffer {} declares {declared} bytes (at most {MAX_BUFFER_BYTES})",
                b.index()
            ));
        }
        total += declared;
        if total > MAX_BUFFER_BYTES {
            return Err(format!("the buffers declare more than {MAX_BUFFER_BYTES} bytes"));
        }
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| format!("buffer {} is the GLB's BIN chunk, which the file lacks", b.index()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                decode_data_uri(uri).map_err(|e| format!("buffer {}: {e}", b.index()))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let path = uri_path(uri, base).map_err(|e| format!("buffer {}: {e}", b.index()))?;
                read_limited(&path, MAX_BUFFER_BYTES).map_err(|e| format!("buffer {}: {e}", b.index()))?
            }
        };
        if (data.len() as u64) < declared {
            return Err(format!(
                "buffer {} declares {declared} bytes but holds {}",
                b.index(),
                data.len()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_uris_and_paths() {
        assert_eq!(
            decode_data_uri("data:application/octet-stream;base64,AAEC").unwrap(),
            vec![0, 1, 2]
        );
        assert!(decode_data_uri("data:text/plain,hello").is_err());
        assert!(decode_data_uri("data:;base64,@@@").is_err());
        let p = uri_path("my%20model.bin", Path::new("/models")).unwrap();
        assert_eq!(p, Path::new("/models/my model.bin"));
        assert!(uri_path("https://example.com/x.bin", Path::new(".")).is_err());
    }
}
