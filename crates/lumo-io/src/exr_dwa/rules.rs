//! DWA channel classification: which scheme (lossy DCT, RLE, or zlib'd
//! "unknown") each channel uses, and which R/G/B triplets are decoded
//! together through the Y'CbCr transform.

use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scheme {
    Unknown,
    LossyDct,
    Rle,
}

/// Sample type of a channel, numbered as in the EXR file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SampleKind {
    Uint = 0,
    Half = 1,
    Float = 2,
}

impl SampleKind {
    pub(crate) fn bytes(self) -> usize {
        match self {
            SampleKind::Half => 2,
            SampleKind::Uint | SampleKind::Float => 4,
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Rule {
    suffix: String,
    scheme: Scheme,
    kind: SampleKind,
    /// Slot in an R,G,B triplet (0, 1, 2), or None.
    csc: Option<usize>,
    case_insensitive: bool,
}

impl Rule {
    fn new(suffix: &str, scheme: Scheme, kind: SampleKind, csc: Option<usize>, ci: bool) -> Self {
        Rule {
            suffix: suffix.to_string(),
            scheme,
            kind,
            csc,
            case_insensitive: ci,
        }
    }

    fn matches(&self, suffix: &str, kind: SampleKind) -> bool {
        if kind != self.kind {
            return false;
        }
        if self.case_insensitive {
            suffix.to_ascii_lowercase() == self.suffix
        } else {
            suffix == self.suffix
        }
    }
}

/// The rules implied by blocks of version 0 and 1, which do not store them.
pub(crate) fn legacy_rules() -> Vec<Rule> {
    use SampleKind::*;
    use Scheme::*;
    let mut rules = Vec::new();
    let lossy: [(&str, Option<usize>); 11] = [
        ("r", Some(0)),
        ("red", Some(0)),
        ("g", Some(1)),
        ("grn", Some(1)),
        ("green", Some(1)),
        ("b", Some(2)),
        ("blu", Some(2)),
        ("blue", Some(2)),
        ("y", None),
        ("by", None),
        ("ry", None),
    ];
    for (name, csc) in lossy {
        rules.push(Rule::new(name, LossyDct, Half, csc, true));
        rules.push(Rule::new(name, LossyDct, Float, csc, true));
    }
    for kind in [Uint, Half, Float] {
        rules.push(Rule::new("a", Rle, kind, None, true));
    }
    rules
}

/// Parse the rule list stored in version-2 blocks (after the u16 total size):
/// per rule a NUL-terminated suffix (< 32 bytes), a byte packing
/// `(csc slot + 1) << 4 | scheme << 2 | case-insensitive`, and the sample type.
pub(crate) fn parse_rules(mut data: &[u8]) -> Result<Vec<Rule>, String> {
    let mut rules = Vec::new();
    while !data.is_empty() {
        let limit = data.len().min(31);
        let nul = data[..limit]
            .iter()
            .position(|&b| b == 0)
            .ok_or("channel rule has an unterminated name")?;
        let suffix = std::str::from_utf8(&data[..nul]).map_err(|_| "channel rule name is not UTF-8")?;
        let rest = &data[nul + 1..];
        if rest.len() < 2 {
            return Err("channel rule is truncated".into());
        }
        let packed = rest[0];
        let csc = match packed >> 4 {
            0 => None,
            v @ 1..=3 => Some(usize::from(v - 1)),
            _ => return Err("channel rule has a corrupt CSC index".into()),
        };
        let scheme = match (packed >> 2) & 3 {
            0 => Scheme::Unknown,
            1 => Scheme::LossyDct,
            2 => Scheme::Rle,
            _ => return Err("channel rule has a corrupt scheme".into()),
        };
        let kind = match rest[1] {
            0 => SampleKind::Uint,
            1 => SampleKind::Half,
            2 => SampleKind::Float,
            _ => return Err("channel rule has a corrupt sample type".into()),
        };
        rules.push(Rule::new(suffix, scheme, kind, csc, packed & 1 == 1));
        data = &rest[2..];
    }
    Ok(rules)
}

/// Result of classifying a block's channels.
pub(crate) struct Classification {
    pub schemes: Vec<Scheme>,
    /// R,G,B triplets (channel indices), in the decoder's order.
    pub csc_sets: Vec<[usize; 3]>,
}

/// Classify channels (given as name + type, in file order) by their name
/// suffix after the last '.'. The last matching rule wins; triplets are
/// grouped by the prefix before the last '.', in sorted prefix order.
pub(crate) fn classify(channels: &[(&str, SampleKind)], rules: &[Rule]) -> Classification {
    let mut schemes = vec![Scheme::Unknown; channels.len()];
    let mut prefixes: BTreeMap<&str, [Option<usize>; 3]> = BTreeMap::new();
    for (index, &(name, kind)) in channels.iter().enumerate() {
        let (prefix, suffix) = match name.rfind('.') {
            Some(dot) => (&name[..dot], &name[dot + 1..]),
            None => ("", name),
        };
        let slots = prefixes.entry(prefix).or_insert([None; 3]);
        for rule in rules.iter().filter(|r| r.matches(suffix, kind)) {
            schemes[index] = rule.scheme;
            if let Some(slot) = rule.csc {
                slots[slot] = Some(index);
            }
        }
    }
    let csc_sets = prefixes
        .values()
        .filter_map(|s| match s {
            [Some(r), Some(g), Some(b)] => Some([*r, *g, *b]),
            _ => None,
        })
        .collect();
    Classification { schemes, csc_sets }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legacy_classification() {
        let chans = [
            ("A", SampleKind::Half),
            ("B", SampleKind::Half),
            ("G", SampleKind::Half),
            ("R", SampleKind::Half),
            ("Z", SampleKind::Float),
            ("diffuse.R", SampleKind::Float),
        ];
        let c = classify(&chans, &legacy_rules());
        assert_eq!(
            c.schemes,
            vec![
                Scheme::Rle,
                Scheme::LossyDct,
                Scheme::LossyDct,
                Scheme::LossyDct,
                Scheme::Unknown,
                Scheme::LossyDct
            ]
        );
        assert_eq!(c.csc_sets, vec![[3, 2, 1]]);
    }

    #[test]
    fn parse_one_rule() {
        // "R", csc slot 0, LOSSY_DCT, case sensitive, HALF
        let data = [b'R', 0, (1 << 4) | (1 << 2), 1];
        let rules = parse_rules(&data).unwrap();
        assert_eq!(rules.len(), 1);
        assert!(rules[0].matches("R", SampleKind::Half));
        assert!(!rules[0].matches("r", SampleKind::Half));
        assert!(parse_rules(&data[..3]).is_err());
        assert!(parse_rules(b"Rx").is_err());
    }
}
