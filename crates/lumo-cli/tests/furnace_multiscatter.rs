//! `lumo furnace` prints every preset before and after multiple-scattering
//! energy compensation ("+ms" rows): rough metals lose energy to the
//! single-scattering lobe and the compensation gives it back.

use std::process::Command;

fn row(out: &str, name: &str) -> Vec<f32> {
    let line = out
        .lines()
        .find(|l| {
            l.split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
                .starts_with(&format!("{name} "))
                && {
                    let rest = l.trim_start_matches(name).trim_start();
                    rest.starts_with(|c: char| c.is_ascii_digit())
                }
        })
        .unwrap_or_else(|| panic!("no row {name:?} in {out}"));
    line.trim_start_matches(name)
        .split_whitespace()
        .map(|v| v.trim_end_matches('!').parse().unwrap())
        .collect()
}

#[test]
fn furnace_shows_multiscatter_before_and_after() {
    let o = Command::new(env!("CARGO_BIN_EXE_lumo"))
        .args(["furnace", "--samples", "4096", "--brdf", "cook-torrance"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let (gold, gold_ms) = (row(&out, "gold"), row(&out, "gold +ms"));
    assert_eq!((gold.len(), gold_ms.len()), (8, 8));
    // Gold's red F0 is 1: a white metal in that channel. Single scattering
    // loses ~10 % at roughness 0.5 (the table shows 0.88-0.92); the
    // compensated albedo is 1 up to the table's Monte Carlo noise (4096
    // samples × 8 angles: ~0.3 %) and the DFG integral's (~0.1 %).
    assert!(gold[7] < 0.93, "{gold:?}");
    assert!((gold_ms[7] - 1.0).abs() < 0.01, "{gold_ms:?}");
    for (b, a) in gold.iter().zip(&gold_ms) {
        assert!(a >= b && *a <= 1.01, "{gold:?} → {gold_ms:?}");
    }
    // Smooth lobes lose nothing, so the compensation changes nothing there.
    assert!((gold[0] - gold_ms[0]).abs() < 1e-3);
    // White diffuse has no specular lobe and no '+ms' row.
    assert!(!out.contains("white-diffuse +ms"));
    assert!(out.contains("largest value with multiple-scattering compensation"));
}
