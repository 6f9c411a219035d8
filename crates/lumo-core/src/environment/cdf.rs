//! Discrete distributions as normalised CDFs, and their inversion: the
//! index i with cdf[i] ≤ u < cdf[i + 1] and u's fraction in that bin (PBR
//! 3rd ed. §13.3.1). The environment sampler inverts two of them per sample
//! (a band, then a patch in it) in tables of megabytes, where a binary
//! search's ~10 dependent loads miss the cache; a guide table (Chen & Asau
//! 1974, the "cutpoint method"; Devroye 1986 §III.2.4) gives, for each of G
//! equal cells of u, the bin that holds the cell's start, so a search
//! reads the guide and a bracket of a few neighbouring values — the same
//! index as the full binary search, bit for bit.

/// Append the normalised CDF of `values` (length + 1 entries, 0 … 1) to
/// `out`; returns the values' sum. All-zero values give a uniform CDF.
pub fn build_cdf(values: &[f32], out: &mut Vec<f32>) -> f32 {
    let start = out.len();
    let mut acc = 0.0f64;
    out.push(0.0);
    for &v in values {
        acc += v as f64;
        out.push(acc as f32);
    }
    let total = acc as f32;
    if total > 0.0 {
        for c in &mut out[start..] {
            *c /= total;
        }
    } else {
        // A black row/map: uniform.
        let n = values.len() as f32;
        for (i, c) in out[start..].iter_mut().enumerate() {
            *c = i as f32 / n;
        }
    }
    if let Some(last) = out.last_mut() {
        *last = 1.0;
    }
    total
}

/// The bin of `cdf` (n + 1 values) holding u: the first index whose value
/// exceeds u, less one, clamped to [0, n − 1] — and u's fraction in it
/// (½ for an empty bin, below 1 always).
#[inline]
pub fn sample_cdf(cdf: &[f32], u: f32) -> (usize, f32) {
    let i = cdf.partition_point(|&c| c <= u);
    bin_fraction(cdf, i, u)
}

/// [`sample_cdf`]'s result from the partition point `p` (the first index
/// with cdf[p] > u).
#[inline]
fn bin_fraction(cdf: &[f32], p: usize, u: f32) -> (usize, f32) {
    let n = cdf.len() - 1;
    let i = p.saturating_sub(1).min(n - 1);
    let (lo, hi) = (cdf[i], cdf[i + 1]);
    let t = if hi > lo {
        ((u - lo) / (hi - lo)).clamp(0.0, 1.0 - f32::EPSILON)
    } else {
        0.5
    };
    (i, t)
}

/// Guide tables of consecutive CDFs of equal length (n + 1 values each),
/// `cells` cells per CDF.
#[derive(Clone, Debug, Default)]
pub struct GuidedCdfs {
    /// Per CDF, cells + 1 entries: entry g is the partition point of g/cells
    /// (the first index whose value exceeds it).
    guide: Vec<u32>,
    cells: usize,
}

impl GuidedCdfs {
    /// Guides for the CDFs `cdfs` (each `len` values) with `cells` cells each (≥ 1).
    pub fn new(cdfs: &[f32], len: usize, cells: usize) -> Self {
        let cells = cells.max(1);
        let mut guide = Vec::with_capacity(cdfs.len() / len.max(1) * (cells + 1));
        for cdf in cdfs.chunks_exact(len) {
            let mut p = 0usize;
            for g in 0..=cells {
                let t = g as f32 / cells as f32;
                while p < cdf.len() && cdf[p] <= t {
                    p += 1;
                }
                guide.push(p as u32);
            }
        }
        GuidedCdfs { guide, cells }
    }

    /// [`sample_cdf`] of the `which`-th CDF, `cdf` its values: equal to it
    /// for every u.
    #[inline]
    pub fn sample(&self, which: usize, cdf: &[f32], u: f32) -> (usize, f32) {
        let base = which * (self.cells + 1);
        let cell = ((u.max(0.0) * self.cells as f32) as usize).min(self.cells - 1);
        let n1 = cdf.len();
        // The partition point lies in [guide[cell], guide[cell + 1]] when
        // cell/cells ≤ u < (cell + 1)/cells; u·cells rounds, so widen the
        // bracket until its ends hold (a step at most).
        let mut lo = self.guide[base + cell] as usize;
        let mut hi = self.guide[base + cell + 1] as usize;
        while lo > 0 && cdf[lo - 1] > u {
            lo -= 1;
        }
        while hi < n1 && cdf[hi] <= u {
            hi += 1;
        }
        let p = lo + cdf[lo..hi].partition_point(|&c| c <= u);
        bin_fraction(cdf, p, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    #[test]
    fn guided_search_equals_the_binary_search() {
        // Skewed CDFs (a spike, empty bins, a uniform one) and u at the
        // cells' edges, 0, just below 1, and beyond [0, 1).
        let rows: [Vec<f32>; 4] = [
            (0..64)
                .map(|i| if i == 17 { 1e4 } else { 0.01 * (i % 5) as f32 })
                .collect(),
            (0..64)
                .map(|i| if (20..24).contains(&i) { 0.0 } else { 1.0 + i as f32 })
                .collect(),
            vec![0.0; 64],
            (0..64).map(|i| ((i * 37) % 11) as f32).collect(),
        ];
        let mut cdfs = Vec::new();
        for r in &rows {
            build_cdf(r, &mut cdfs);
        }
        for cells in [1, 3, 16, 64, 200] {
            let g = GuidedCdfs::new(&cdfs, 65, cells);
            let mut rng = Rng::new(5, cells as u64);
            let mut us: Vec<f32> = (0..2000).map(|_| rng.next_f32()).collect();
            us.extend((0..=cells).map(|k| k as f32 / cells as f32));
            us.extend([0.0, 1.0 - f32::EPSILON, 1.0, -0.1, 1.5, 17.0 / 64.0]);
            for (w, cdf) in cdfs.chunks_exact(65).enumerate() {
                for &u in &us {
                    assert_eq!(g.sample(w, cdf, u), sample_cdf(cdf, u), "cells {cells}, cdf {w}, u {u}");
                }
            }
        }
    }
}
