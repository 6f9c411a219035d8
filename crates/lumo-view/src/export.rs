//! The panel's "Bake for an engine": the environment on screen baked for a
//! consumer (`--target` bevy, gltf, filament, three, cesium or lumo) with
//! what `lumo bake ENV --target T` does when given no other flag
//! (`lumo_app::target::default_request`; lumo-cli's tests hold the two
//! equal), into the folder `NAME-T` — the files and folders that command
//! writes into its `-o` folder, byte for byte.
//!
//! - On the desktop a thread bakes, and the set is written beside the
//!   screenshots (each file atomically; all or none).
//! - In a browser page a Web Worker bakes (`crate::worker`: web/worker.js
//!   runs [`bake_zip`] in its own instance of the page's wasm), so the page
//!   keeps drawing and the progress bar moves; the set arrives as one
//!   `NAME-T.zip` download (browsers make no folders). Where no worker
//!   can start, the bake runs on the page's thread and the page waits.
//!
//! The environment is the map as loaded: rotation and intensity are the
//! engine's to apply, as for `lumo bake`.

use lumo_app::target::{self, Encoded, Target};
use lumo_core::scene::EnvSource;
use std::path::Path;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::Arc;

/// `NAME-T`: the folder (desktop) or the zip's stem (page) of a bake.
pub fn folder_name(source: &EnvSource, t: Target) -> String {
    format!("{}-{}", lumo_app::environment::source_name(source), t.name())
}

/// Bake `source` for `t` as the command does, the files encoded for the
/// folder `root` (nothing written). `progress` gets the fraction done.
pub fn bake_files(
    t: Target,
    source: EnvSource,
    root: &Path,
    progress: &(dyn Fn(f32) + Sync),
) -> Result<Encoded, String> {
    let (req, encoding) = t.default_request(source);
    let mips = req.validate()?;
    let total = req.texels(mips).max(1) as f64;
    let done = std::sync::atomic::AtomicU64::new(0);
    let name = lumo_app::environment::source_name(&req.source);
    let notes = lumo_app::Notes::silent();
    target::encode(t, &req, encoding, root, &name, &notes, &|n| {
        let d = done.fetch_add(n as u64, Ordering::Relaxed) + n as u64;
        progress((d as f64 / total).min(1.0) as f32);
    })
}

/// The page's worker entry (crates/lumo-web's `bake_zip`, called from
/// web/worker.js): `target` by its `--target` name, the environment a
/// built-in (`builtin`) or an RGB equirect (`name`, `width` × `height`,
/// `rgb` interleaved). Returns the zip's file name and bytes.
pub fn bake_zip(
    target_name: &str,
    builtin: &str,
    name: &str,
    width: usize,
    height: usize,
    rgb: &[f32],
    progress: &(dyn Fn(f32) + Sync),
) -> Result<(String, Vec<u8>), String> {
    let t = Target::from_name(target_name).ok_or_else(|| format!("unknown bake target '{target_name}'"))?;
    let source = if builtin.is_empty() {
        let pixels = rgb
            .chunks_exact(3)
            .map(|c| lumo_core::glam::Vec3::new(c[0], c[1], c[2]))
            .collect();
        let image = lumo_core::image::Image::from_pixels(width, height, pixels)
            .filter(|_| rgb.len() == 3 * width * height)
            .ok_or_else(|| format!("{name}: {width}×{height} texels expected, {} values given", rgb.len()))?;
        EnvSource::Image {
            name: name.to_string(),
            image: Arc::new(image),
        }
    } else {
        EnvSource::Builtin(builtin.to_string())
    };
    let folder = folder_name(&source, t);
    let root = Path::new(&folder);
    let encoded = bake_files(t, source, root, progress)?;
    Ok((format!("{folder}.zip"), encoded.files.zip(root)?))
}

/// A bake under way.
pub struct Export {
    pub target: Target,
    /// Fraction done, ×10⁶.
    done: Arc<AtomicU32>,
    rx: Receiver<Result<String, String>>,
    /// Kept alive while the bake runs (the page's worker and its handler).
    #[cfg(target_arch = "wasm32")]
    _worker: Option<crate::worker::Running>,
}

impl Export {
    /// Start baking `source` for `t`; the desktop writes into `dir`.
    pub fn start(t: Target, source: &EnvSource, dir: &Path) -> Result<Export, String> {
        let (tx, rx) = std::sync::mpsc::channel();
        let done = Arc::new(AtomicU32::new(0));
        #[cfg(target_arch = "wasm32")]
        {
            let _ = dir;
            let worker = crate::worker::export(t, source, done.clone(), tx)?;
            Ok(Export {
                target: t,
                done,
                rx,
                _worker: worker,
            })
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let root = dir.join(folder_name(source, t));
            let (source, d) = (source.clone(), done.clone());
            crate::background::spawn("lumo-export", move || {
                let r = bake_files(t, source, &root, &|f| d.store((f * 1e6) as u32, Ordering::Relaxed))
                    .and_then(|e| e.files.commit())
                    .map(|files| format!("wrote {} file(s) to {}", files.len(), root.display()));
                let _ = tx.send(r);
            })?;
            Ok(Export { target: t, done, rx })
        }
    }

    /// Fraction done, 0..1.
    pub fn fraction(&self) -> f32 {
        self.done.load(Ordering::Relaxed) as f32 * 1e-6
    }

    /// The outcome once the bake is over: what was written or downloaded,
    /// or the error line.
    pub fn poll(&self) -> Option<Result<String, String>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(format!("the {} bake stopped", self.target.name()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::glam::Vec3;

    /// A small map with a bright patch (the extraction of the lumo target
    /// finds it), as RGB floats.
    fn map() -> (usize, usize, Vec<f32>) {
        let (w, h) = (64, 32);
        let mut rgb = Vec::with_capacity(3 * w * h);
        for y in 0..h {
            for x in 0..w {
                let v = if (30..33).contains(&x) && (8..10).contains(&y) {
                    Vec3::splat(500.0)
                } else {
                    Vec3::new(0.2 + x as f32 / 200.0, 0.3, 0.1 + y as f32 / 100.0)
                };
                rgb.extend_from_slice(&v.to_array());
            }
        }
        (w, h, rgb)
    }

    /// The page's zip holds what `lumo bake studio.hdr --target T -o DIR`
    /// writes into DIR/studio-T: the same names, byte for byte.
    #[test]
    fn the_pages_zip_is_the_commands_folder() {
        use std::io::Read;
        let (w, h, rgb) = map();
        let dir = std::env::temp_dir().join(format!("lumo-export-{}", std::process::id()));
        for t in [Target::Bevy, Target::Lumo, Target::Three] {
            let last = AtomicU32::new(0);
            let (zip_name, zip) = bake_zip(t.name(), "", "studio.hdr", w, h, &rgb, &|f| {
                last.store((f * 1e6) as u32, Ordering::Relaxed)
            })
            .unwrap();
            assert_eq!(zip_name, format!("studio-{}.zip", t.name()));
            if t.bakes_chain() {
                assert_eq!(last.load(Ordering::Relaxed), 1_000_000, "progress reaches 1");
            }
            // What the command writes for the same map.
            let image =
                lumo_core::image::Image::from_pixels(w, h, rgb.chunks(3).map(Vec3::from_slice).collect()).unwrap();
            let source = EnvSource::Image {
                name: "studio.hdr".into(),
                image: Arc::new(image),
            };
            let (req, encoding) = t.default_request(source);
            let out = dir.join(t.name());
            let written = target::write(
                target::encode(t, &req, encoding, &out, "studio", &lumo_app::Notes::silent(), &|_| {}).unwrap(),
            )
            .unwrap();
            let mut z = zip::ZipArchive::new(std::io::Cursor::new(zip)).unwrap();
            assert_eq!(z.len(), written.files.len(), "{}", t.name());
            for f in &written.files {
                let rel = f.strip_prefix(&out).unwrap();
                let key: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into())
                    .collect();
                let mut got = Vec::new();
                z.by_name(&key.join("/")).unwrap().read_to_end(&mut got).unwrap();
                assert!(
                    got == std::fs::read(f).unwrap(),
                    "{}: {} differs",
                    t.name(),
                    rel.display()
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The desktop's button: a thread bakes, the progress reaches 1, and
    /// DIR/studio-bevy holds the command's files.
    #[test]
    fn the_desktop_writes_the_folder_in_the_background() {
        let (w, h, rgb) = map();
        let image = lumo_core::image::Image::from_pixels(w, h, rgb.chunks(3).map(Vec3::from_slice).collect()).unwrap();
        let source = EnvSource::Image {
            name: "studio.hdr".into(),
            image: Arc::new(image),
        };
        let dir = std::env::temp_dir().join(format!("lumo-export-desk-{}", std::process::id()));
        let x = Export::start(Target::Bevy, &source, &dir).unwrap();
        let t0 = std::time::Instant::now();
        let r = loop {
            if let Some(r) = x.poll() {
                break r;
            }
            assert!(t0.elapsed().as_secs() < 120, "the bake never finished");
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let line = r.unwrap();
        assert!(
            line.contains("wrote 2 file(s)") && line.contains("studio-bevy"),
            "{line}"
        );
        assert_eq!(x.fraction(), 1.0);
        let (req, encoding) = Target::Bevy.default_request(source);
        let e = target::encode(
            Target::Bevy,
            &req,
            encoding,
            &dir.join("studio-bevy"),
            "studio",
            &lumo_app::Notes::silent(),
            &|_| {},
        )
        .unwrap();
        for p in e.files.paths() {
            assert!(
                std::fs::read(&p).unwrap() == e.files.bytes(&p).unwrap(),
                "{}",
                p.display()
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_requests_are_one_line() {
        let e = bake_zip("unity", "sky", "", 0, 0, &[], &|_| {}).unwrap_err();
        assert!(e.contains("unity") && !e.contains('\n'), "{e}");
        let e = bake_zip("bevy", "", "x.hdr", 4, 2, &[1.0; 5], &|_| {}).unwrap_err();
        assert!(e.contains("x.hdr") && !e.contains('\n'), "{e}");
        let e = bake_zip("bevy", "nowhere", "", 0, 0, &[], &|_| {}).unwrap_err();
        assert!(e.contains("nowhere"), "{e}");
    }
}
