//! The page's bake: a module Web Worker (web/worker.js, beside the page)
//! loads the page's own wasm and runs [`super::bake_zip`] there, posting
//! `{progress}` as it goes and `{name, zip}` (or `{error}`) at the end; the
//! page turns the zip into a download. Nothing is shared between the two
//! instances but these messages (a page without cross-origin isolation has
//! no shared memory), so the map travels as a Float32Array of RGB texels.

use super::{bake_zip, Target};
use lumo_core::scene::EnvSource;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

type Outcome = Sender<Result<String, String>>;

/// The worker of a running bake and its handlers; dropping it stops the
/// worker.
pub(crate) struct Running {
    worker: web_sys::Worker,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl Drop for Running {
    fn drop(&mut self) {
        self.worker.terminate();
    }
}

fn js_line(e: JsValue) -> String {
    e.as_string()
        .or_else(|| e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())))
        .unwrap_or_else(|| format!("{e:?}"))
}

fn set(o: &js_sys::Object, key: &str, v: &JsValue) {
    let _ = js_sys::Reflect::set(o, &key.into(), v);
}

fn get(o: &JsValue, key: &str) -> Option<JsValue> {
    js_sys::Reflect::get(o, &key.into()).ok().filter(|v| !v.is_undefined())
}

/// Offer `bytes` to the user as the download `name`.
fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document to download into")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let bag = web_sys::BlobPropertyBag::new();
    bag.set_type("application/zip");
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &bag).map_err(js_line)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js_line)?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(js_line)?
        .dyn_into()
        .map_err(|_| "no <a> element")?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    // The browser reads the blob after this task: free it a minute later.
    let free = Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(free.unchecked_ref(), 60_000);
    }
    Ok(())
}

fn downloaded(name: &str, bytes: &[u8]) -> Result<String, String> {
    download(name, bytes)?;
    Ok(format!("downloaded {name} ({:.1} MB)", bytes.len() as f64 / 1e6))
}

/// The worker's message: the target and the map.
fn message(t: Target, source: &EnvSource) -> Result<js_sys::Object, String> {
    let m = js_sys::Object::new();
    set(&m, "target", &t.name().into());
    match source {
        EnvSource::Builtin(n) => set(&m, "builtin", &n.as_str().into()),
        EnvSource::Image { name, image } => {
            let rgb: Vec<f32> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
            set(&m, "name", &name.as_str().into());
            set(&m, "width", &(image.width as u32).into());
            set(&m, "height", &(image.height as u32).into());
            set(&m, "rgb", &js_sys::Float32Array::from(&rgb[..]).into());
        }
        EnvSource::File(p) => return Err(format!("{}: a page bakes the maps it was given", p.display())),
    }
    Ok(m)
}

/// Start the bake in a worker; where none can start, bake here (the page
/// waits) and return `None`.
pub(crate) fn start(
    t: Target,
    source: &EnvSource,
    done: Arc<AtomicU32>,
    tx: Outcome,
) -> Result<Option<Running>, String> {
    let msg = message(t, source)?;
    let opts = web_sys::WorkerOptions::new();
    opts.set_type(web_sys::WorkerType::Module);
    let Ok(worker) = web_sys::Worker::new_with_options("./worker.js", &opts) else {
        web_sys::console::warn_1(&"lumo-web: no worker for the bake; the page waits for it".into());
        let (builtin, name, w, h, rgb) = match source {
            EnvSource::Builtin(n) => (n.clone(), String::new(), 0, 0, Vec::new()),
            EnvSource::Image { name, image } => (
                String::new(),
                name.clone(),
                image.width,
                image.height,
                image.pixels.iter().flat_map(|p| p.to_array()).collect(),
            ),
            EnvSource::File(_) => unreachable!("refused by message()"),
        };
        let r = bake_zip(t.name(), &builtin, &name, w, h, &rgb, &|f| {
            done.store((f * 1e6) as u32, Ordering::Relaxed)
        })
        .and_then(|(name, zip)| downloaded(&name, &zip));
        let _ = tx.send(r);
        return Ok(None);
    };
    let tx_err = tx.clone();
    let on_message = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
        let data = e.data();
        if let Some(p) = get(&data, "progress").and_then(|v| v.as_f64()) {
            done.store((p.clamp(0.0, 1.0) * 1e6) as u32, Ordering::Relaxed);
        } else if let Some(err) = get(&data, "error") {
            let _ = tx.send(Err(js_line(err)));
        } else if let (Some(name), Some(zip)) = (get(&data, "name").and_then(|n| n.as_string()), get(&data, "zip")) {
            done.store(1_000_000, Ordering::Relaxed);
            let bytes = js_sys::Uint8Array::new(&zip).to_vec();
            let _ = tx.send(downloaded(&name, &bytes));
        }
    });
    let on_error = Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |e: web_sys::ErrorEvent| {
        let _ = tx_err.send(Err(format!("the bake worker (worker.js) failed: {}", e.message())));
    });
    worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
    worker.post_message(&msg).map_err(js_line)?;
    Ok(Some(Running {
        worker,
        _on_message: on_message,
        _on_error: on_error,
    }))
}
