//! The lossless sub-streams of a DWA block: zlib, the DC stream's ZIP
//! predictor + byte interleave, and OpenEXR's byte RLE.

use std::io::Read;

/// Inflate a zlib stream that must produce exactly `expected` bytes.
/// Never allocates more than `expected` (+1 to detect overlong streams).
pub(crate) fn inflate_exact(data: &[u8], expected: usize, what: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let mut decoder = flate2::read::ZlibDecoder::new(data).take(expected as u64 + 1);
    decoder
        .read_to_end(&mut out)
        .map_err(|e| format!("{what} stream is not valid zlib data ({e})"))?;
    if out.len() < expected {
        return Err(format!("{what} stream ends early ({} of {expected} bytes)", out.len()));
    }
    if out.len() > expected {
        return Err(format!("{what} stream inflates to more than {expected} bytes"));
    }
    Ok(out)
}

/// Undo OpenEXR's ZIP pre-filter in place: a byte delta predictor
/// (`t[i] = t[i-1] + t[i] - 128`), then the split of even- and odd-indexed
/// bytes into two halves. Returns the reassembled bytes.
pub(crate) fn unzip_predictor(mut t: Vec<u8>) -> Vec<u8> {
    for i in 1..t.len() {
        t[i] = t[i - 1].wrapping_add(t[i]).wrapping_sub(128);
    }
    let n = t.len();
    let half = n.div_ceil(2);
    let mut out = Vec::with_capacity(n);
    let (first, second) = t.split_at(half);
    for (i, &a) in first.iter().enumerate() {
        out.push(a);
        if let Some(&b) = second.get(i) {
            out.push(b);
        }
    }
    out
}

/// OpenEXR's byte RLE: a signed count byte `c`; `c < 0` copies `-c` literal
/// bytes, `c >= 0` repeats the next byte `c + 1` times. The output must be
/// exactly `expected` bytes long.
pub(crate) fn rle_decode(data: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let mut i = 0;
    while i < data.len() {
        let count = data[i] as i8;
        i += 1;
        if count < 0 {
            let n = usize::from(count.unsigned_abs());
            let lit = data
                .get(i..i + n)
                .ok_or_else(|| "RLE literal run ends early".to_string())?;
            if out.len() + n > expected {
                return Err("RLE data decodes to more than declared".into());
            }
            out.extend_from_slice(lit);
            i += n;
        } else {
            let n = count as usize + 1;
            let &b = data.get(i).ok_or_else(|| "RLE repeat run ends early".to_string())?;
            if out.len() + n > expected {
                return Err("RLE data decodes to more than declared".into());
            }
            out.resize(out.len() + n, b);
            i += 1;
        }
    }
    if out.len() != expected {
        return Err(format!("RLE data decodes to {} bytes, expected {expected}", out.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rle_roundtrip_small() {
        // 3x 'a', then literal "xyz"
        let data = [2u8, b'a', (-3i8) as u8, b'x', b'y', b'z'];
        assert_eq!(rle_decode(&data, 6).unwrap(), b"aaaxyz");
        assert!(rle_decode(&data, 5).is_err());
        assert!(rle_decode(&data[..4], 6).is_err());
    }

    #[test]
    fn predictor_interleave() {
        // bytes [1,2,3,4,5] split into [1,3,5] [2,4], then delta-coded
        let split = [1u8, 3, 5, 2, 4];
        let mut coded = vec![split[0]];
        for i in 1..split.len() {
            coded.push(split[i].wrapping_sub(split[i - 1]).wrapping_add(128));
        }
        assert_eq!(unzip_predictor(coded), vec![1, 2, 3, 4, 5]);
    }
}
