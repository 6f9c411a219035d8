//! lumo-web: the viewer in a browser page. The wasm32 build of lumo-view
//! (the same panel, state machine, renderer and maths as `lumo view`),
//! with the page's entry points for JavaScript (web/index.html):
//!
//! - `start(canvas_id, args)`: run the viewer on that `<canvas>`. `args` are
//!   `lumo view`'s own words (`"layered --mode prefiltered --spp 8"`),
//!   parsed by the same lumo-app argument groups ([`PageArgs`]), so a page
//!   and a command given the same words show the same image. Err: one line
//!   (an unknown flag, a bad value).
//! - `load_file(name, bytes)`: a file from the page's picker or a drop
//!   (.hdr, .exr, .ktx2: the environment; .glb, .gltf: the scene); a bad one is an error
//!   line in the panel and in the canvas' `data-error`.
//!
//! - `bake(target)`: bake the environment on screen for an engine (bevy,
//!   gltf, filament, three, cesium, lumo) and download it as one zip, as
//!   the panel's "Bake and download" does (`data-export` follows it).
//! - `bake_zip(target, builtin, name, width, height, rgb, progress)`: the
//!   bake itself, which web/worker.js runs in a Web Worker (its own
//!   instance of this wasm): lumo-view's `export::bake_zip`.
//! - `bake_map(width, height, rgb)`: the prefiltered mode's map bake, which
//!   the worker runs for the viewer (lumo-view's
//!   `ShadingData::bake_map_f32s`).
//!
//! The viewer reports its progress on the canvas' `data-*` attributes
//! (lumo-view's `app::web`). Everything here but the argument parsing is
//! wasm32-only; natively this crate only checks its flags (tests below).

use clap::Parser;
use lumo_app::args::ViewerArgs;

/// The page's flags: `lumo view`'s interactive group (lumo-app's
/// `ViewerArgs`), nothing else — no scripted run, no adapter choice (the
/// browser has one), no files on disk (the input is a built-in scene or
/// environment; files arrive through `load_file`).
#[derive(Parser, Debug)]
#[command(
    name = "lumo-web",
    no_binary_name = true,
    disable_help_flag = true,
    disable_version_flag = true
)]
pub struct PageArgs {
    #[command(flatten)]
    pub viewer: ViewerArgs,
}

impl PageArgs {
    /// Parse the page's words (split on whitespace), one line on error.
    pub fn parse_words(words: &str) -> Result<PageArgs, String> {
        PageArgs::try_parse_from(words.split_whitespace()).map_err(|e| {
            let text = e.to_string();
            let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("bad arguments");
            format!("lumo-web: {}", first.trim_start_matches("error: "))
        })
    }
}

#[cfg(target_arch = "wasm32")]
mod page {
    use super::PageArgs;
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;

    /// Write a panic to the console and to the canvas' `data-error`: a
    /// blank page must still say why.
    fn install_panic_hook(canvas: web_sys::HtmlCanvasElement) {
        std::panic::set_hook(Box::new(move |info| {
            let line = format!("lumo-web: internal error: {info}");
            web_sys::console::error_1(&line.clone().into());
            let _ = canvas.set_attribute("data-state", "failed");
            let _ = canvas.set_attribute("data-error", &line);
        }));
    }

    /// Run the viewer on the canvas `canvas_id` with `lumo view`'s words.
    #[wasm_bindgen]
    pub fn start(canvas_id: &str, args: &str) -> Result<(), JsValue> {
        let canvas = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id(canvas_id))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
            .ok_or_else(|| JsValue::from_str(&format!("lumo-web: no <canvas id=\"{canvas_id}\"> in the page")))?;
        install_panic_hook(canvas.clone());
        let fail = |e: String| {
            let _ = canvas.set_attribute("data-state", "failed");
            let _ = canvas.set_attribute("data-error", &e);
            JsValue::from_str(&e)
        };
        let a = PageArgs::parse_words(args).map_err(fail)?.viewer;
        let (scene, settings, warnings) =
            lumo_view::config::scene_and_settings(&a, a.scene.overrides()).map_err(fail)?;
        for w in warnings {
            web_sys::console::warn_1(&format!("lumo-web: {w}").into());
        }
        let config = lumo_view::ViewConfig {
            scene,
            settings,
            follow_viewport: !a.sized(),
            adapter: lumo_app::device::Adapter::Auto,
            select: a.select,
            auto_samples: !a.sampling.any_count(),
            script: None,
        };
        lumo_view::run_web(config, canvas.clone()).map_err(fail)
    }

    /// A file from the page (picker or drop): an environment or a glTF model.
    #[wasm_bindgen]
    pub fn load_file(name: String, bytes: Vec<u8>) {
        lumo_view::give_file(name, bytes);
    }

    /// Bake the environment on screen for `target` and download the zip.
    #[wasm_bindgen]
    pub fn bake(target: String) {
        lumo_view::ask_export(target);
    }

    thread_local! {
        /// The worker's progress callback: the bake's progress closure
        /// must be `Sync` (rayon's), a JS function is not, and a worker has
        /// one thread.
        static PROGRESS: std::cell::RefCell<Option<(js_sys::Function, f32)>> = const { std::cell::RefCell::new(None) };
    }

    /// The worker's map bake for the prefiltered mode (web/worker.js).
    #[wasm_bindgen]
    pub fn bake_map(width: u32, height: u32, rgb: Vec<f32>) -> Result<Vec<f32>, JsValue> {
        lumo_view::shading::ShadingData::bake_map_f32s(width as usize, height as usize, &rgb)
            .map_err(|e| JsValue::from_str(&e))
    }

    /// The worker's entry (web/worker.js): the zip's name and bytes as
    /// `{name, zip}`; `progress(fraction)` is called every 1 %.
    #[wasm_bindgen]
    pub fn bake_zip(
        target: &str,
        builtin: &str,
        name: &str,
        width: u32,
        height: u32,
        rgb: Vec<f32>,
        progress: js_sys::Function,
    ) -> Result<js_sys::Object, JsValue> {
        std::panic::set_hook(Box::new(|info| {
            web_sys::console::error_1(&format!("lumo-web (bake worker): internal error: {info}").into());
        }));
        PROGRESS.with(|p| *p.borrow_mut() = Some((progress, -1.0)));
        let report = |f: f32| {
            PROGRESS.with(|p| {
                if let Some((js, last)) = &mut *p.borrow_mut() {
                    if f - *last >= 0.01 || (f >= 1.0 && *last < 1.0) {
                        *last = f;
                        let _ = js.call1(&JsValue::NULL, &JsValue::from_f64(f as f64));
                    }
                }
            })
        };
        let r = lumo_view::export::bake_zip(target, builtin, name, width as usize, height as usize, &rgb, &report);
        PROGRESS.with(|p| *p.borrow_mut() = None);
        let (zip_name, bytes) = r.map_err(|e| JsValue::from_str(&e))?;
        let out = js_sys::Object::new();
        js_sys::Reflect::set(&out, &"name".into(), &zip_name.into())?;
        js_sys::Reflect::set(&out, &"zip".into(), &js_sys::Uint8Array::from(&bytes[..]).into())?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::PageArgs;

    #[test]
    fn the_page_takes_lumo_views_words_and_refuses_others_in_one_line() {
        let a = PageArgs::parse_words("layered --mode prefiltered --spp 8 --exposure -1 --target-spp 24")
            .unwrap()
            .viewer;
        assert_eq!(a.target_spp, 24);
        assert_eq!(a.input.as_deref(), Some("layered"));
        assert_eq!(a.sampling.mode, lumo_core::estimate::Mode::Prefiltered);
        assert!(a.sampling.any_count());
        assert_eq!(a.exposure.exposure, -1.0);
        assert!(PageArgs::parse_words("").unwrap().viewer.input.is_none());
        for bad in ["--frames 3", "--mode fast", "--spp x", "--adapter software"] {
            let e = PageArgs::parse_words(bad).unwrap_err();
            assert!(e.starts_with("lumo-web: ") && !e.contains('\n'), "{bad}: {e}");
        }
    }
}
