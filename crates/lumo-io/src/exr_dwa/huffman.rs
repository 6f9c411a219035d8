//! Decoder for OpenEXR's static 16-bit Huffman code (from PIZ, used by DWA
//! for the AC coefficients).
//!
//! Layout: five little-endian u32 (`min symbol`, `max symbol`, table length,
//! number of code bits, reserved), then the code-length table, then the
//! MSB-first bit stream. The table packs one 6-bit length per symbol in
//! `min..=max`; 59..=62 mean runs of 2..=5 zero lengths, 63 is followed by 8
//! bits giving a zero run of 6..=261. Codes are canonical, longest codes
//! taking the smallest values. The symbol `max` is the run-length code: it is
//! followed by 8 bits that repeat the previous symbol that many times.

const ENCODE_SIZE: usize = (1 << 16) + 1;
const MAX_CODE_LEN: usize = 58;
const SHORT_ZEROCODE_RUN: u64 = 59;
const LONG_ZEROCODE_RUN: u64 = 63;
const SHORTEST_LONG_RUN: usize = 2 + (LONG_ZEROCODE_RUN - SHORT_ZEROCODE_RUN) as usize;
/// Codes up to this length are decoded with one table lookup.
const FAST_BITS: usize = 12;

/// MSB-first bit reader over `data`, limited to `len` bits.
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    len: usize,
}

impl Bits<'_> {
    /// The next `n` (1..=64) bits, zero padded past the end of the data.
    #[inline]
    fn peek(&self, n: usize) -> u64 {
        let byte = self.pos >> 3;
        let window = match self.data.get(byte..byte + 16) {
            Some(s) => {
                let mut b = [0u8; 16];
                b.copy_from_slice(s);
                u128::from_be_bytes(b)
            }
            None => {
                let mut b = [0u8; 16];
                for (k, v) in b.iter_mut().enumerate() {
                    *v = self.data.get(byte + k).copied().unwrap_or(0);
                }
                u128::from_be_bytes(b)
            }
        };
        ((window << (self.pos & 7)) >> (128 - n)) as u64
    }

    #[inline]
    fn take(&mut self, n: usize) -> Result<u64, String> {
        if self.pos + n > self.len {
            return Err("AC Huffman stream ends early".into());
        }
        let v = self.peek(n);
        self.pos += n;
        Ok(v)
    }
}

/// Canonical code book: per length, the first code value and its symbols.
struct CodeBook {
    /// `fast[prefix]` = (symbol, length) for codes of at most FAST_BITS bits;
    /// length 0 marks "longer code, use the slow path".
    fast: Vec<(u32, u8)>,
    /// For each length: (first code, symbols in increasing order).
    by_len: Vec<(u64, Vec<u32>)>,
    min_long: usize,
}

fn read_code_lengths(bits: &mut Bits, min: usize, max: usize) -> Result<Vec<u8>, String> {
    let mut lengths = vec![0u8; ENCODE_SIZE];
    let mut sym = min;
    while sym <= max {
        let l = bits.take(6).map_err(|_| "AC Huffman table ends early".to_string())?;
        if l == LONG_ZEROCODE_RUN {
            let run = bits.take(8).map_err(|_| "AC Huffman table ends early".to_string())? as usize + SHORTEST_LONG_RUN;
            if sym + run > max + 1 {
                return Err("AC Huffman table is too long".into());
            }
            sym += run;
        } else if l >= SHORT_ZEROCODE_RUN {
            let run = (l - SHORT_ZEROCODE_RUN) as usize + 2;
            if sym + run > max + 1 {
                return Err("AC Huffman table is too long".into());
            }
            sym += run;
        } else {
            lengths[sym] = l as u8;
            sym += 1;
        }
    }
    Ok(lengths)
}

fn build_code_book(lengths: &[u8], min: usize, max: usize) -> Result<CodeBook, String> {
    let mut count = [0u64; MAX_CODE_LEN + 1];
    for &l in &lengths[min..=max] {
        count[usize::from(l)] += 1;
    }
    // Canonical assignment, from the longest codes (smallest values) up.
    let mut first = [0u64; MAX_CODE_LEN + 1];
    let mut c = 0u64;
    for l in (1..=MAX_CODE_LEN).rev() {
        first[l] = c;
        c = (c + count[l]) >> 1;
    }
    let mut by_len: Vec<(u64, Vec<u32>)> = (0..=MAX_CODE_LEN).map(|l| (first[l], Vec::new())).collect();
    let mut fast = vec![(0u32, 0u8); 1 << FAST_BITS];
    let mut min_long = MAX_CODE_LEN + 1;
    for (sym, &l) in lengths.iter().enumerate().take(max + 1).skip(min) {
        let l = usize::from(l);
        if l == 0 {
            continue;
        }
        let entry = &mut by_len[l];
        let code = entry.0 + entry.1.len() as u64;
        if code >> l != 0 {
            return Err("invalid AC Huffman code table".into());
        }
        entry.1.push(sym as u32);
        if l <= FAST_BITS {
            let shift = FAST_BITS - l;
            let start = (code as usize) << shift;
            for slot in &mut fast[start..start + (1 << shift)] {
                *slot = (sym as u32, l as u8);
            }
        } else {
            min_long = min_long.min(l);
        }
    }
    Ok(CodeBook { fast, by_len, min_long })
}

impl CodeBook {
    /// Decode one symbol, returning it and advancing the reader.
    #[inline]
    fn decode(&self, bits: &mut Bits) -> Result<u32, String> {
        let (sym, len) = self.fast[bits.peek(FAST_BITS) as usize];
        if len != 0 {
            bits.take(usize::from(len))?;
            return Ok(sym);
        }
        for l in self.min_long..=MAX_CODE_LEN {
            let (first, syms) = &self.by_len[l];
            if syms.is_empty() {
                continue;
            }
            let v = bits.peek(l);
            if v >= *first && v - first < syms.len() as u64 {
                bits.take(l)?;
                return Ok(syms[(v - first) as usize]);
            }
        }
        Err("invalid code in AC Huffman stream".into())
    }
}

fn read_u32(data: &[u8], at: usize) -> u32 {
    let mut b = [0u8; 4];
    b.copy_from_slice(&data[at..at + 4]);
    u32::from_le_bytes(b)
}

/// Decode a Huffman-compressed block into exactly `count` u16 values.
pub(crate) fn decode(data: &[u8], count: usize) -> Result<Vec<u16>, String> {
    if data.len() < 20 {
        return Err("AC Huffman header is truncated".into());
    }
    let min = read_u32(data, 0) as usize;
    let max = read_u32(data, 4) as usize;
    let n_bits = read_u32(data, 12) as usize;
    if min >= ENCODE_SIZE || max >= ENCODE_SIZE || min > max {
        return Err("AC Huffman header has an invalid symbol range".into());
    }
    let body = &data[20..];
    let mut table_bits = Bits {
        data: body,
        pos: 0,
        len: body.len() * 8,
    };
    let lengths = read_code_lengths(&mut table_bits, min, max)?;
    let stream = &body[table_bits.pos.div_ceil(8)..];
    if n_bits > stream.len() * 8 {
        return Err("AC Huffman stream ends early (bit count beyond block)".into());
    }
    let book = build_code_book(&lengths, min, max)?;
    let run_code = max as u32;

    let mut out: Vec<u16> = Vec::with_capacity(count);
    let mut bits = Bits {
        data: stream,
        pos: 0,
        len: n_bits,
    };
    while bits.pos < bits.len {
        let sym = book.decode(&mut bits)?;
        if sym == run_code {
            let run = bits.take(8)? as usize;
            let &prev = out.last().ok_or("AC Huffman run without a preceding value")?;
            if out.len() + run > count {
                return Err("AC Huffman stream decodes to too many values".into());
            }
            out.resize(out.len() + run, prev);
        } else {
            if out.len() >= count {
                return Err("AC Huffman stream decodes to too many values".into());
            }
            // Symbols other than the run code are < 65536.
            out.push(sym as u16);
        }
    }
    if out.len() != count {
        return Err(format!("AC stream ends early ({} of {count} values)", out.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-built stream: symbols {5: len 1, 6: len 2, 7 (run code): len 2}.
    #[test]
    fn tiny_stream() {
        // Canonical: longest first. len2: count 2 -> codes 0,1 (syms 6,7);
        // len1: first = (0 + 2) >> 1 = 1 -> sym 5 = '1'.
        // Table for syms 5..=7: lengths 1,2,2 in 6-bit fields = 18 bits.
        let mut table = Vec::new();
        let fields: u32 = (1 << 12) | (2 << 6) | 2; // 000001 000010 000010
        let packed = fields << (32 - 18);
        table.extend_from_slice(&packed.to_be_bytes()[..3]);
        // Stream: 5, 6, run(3) => "1" "00" "01" "00000011" = 13 bits.
        let stream_bits: u32 = 0b1_0001_0000_0011;
        let stream = (stream_bits << (32 - 13)).to_be_bytes();
        let mut data = Vec::new();
        for v in [5u32, 7, 0, 13, 0] {
            data.extend_from_slice(&v.to_le_bytes());
        }
        data.extend_from_slice(&table);
        data.extend_from_slice(&stream[..2]);
        assert_eq!(decode(&data, 5).unwrap(), vec![5, 6, 6, 6, 6]);
        assert!(decode(&data, 4).is_err());
        assert!(decode(&data, 6).is_err());
        assert!(decode(&data[..22], 5).is_err());
    }
}
