//! The page's Web Worker (web/worker.js, beside the page): it loads the
//! page's own wasm and runs one of two bakes there, so the page keeps
//! drawing — the panel's bake for an engine (`{job: "export"}`:
//! [`crate::export::bake_zip`], answered `{name, zip}`) and the
//! prefiltered mode's map bake (`{job: "map"}`:
//! [`crate::shading::ShadingData::bake_map_f32s`], answered `{map}`). Either posts
//! `{progress}` as it goes, or `{error}`. Nothing is shared between the two
//! instances but these messages (a page without cross-origin isolation has
//! no shared memory), so a map travels as a Float32Array of RGB texels.

use crate::export::bake_zip;
use lumo_app::target::Target;
use lumo_core::environment::Environment;
use lumo_core::image::Image;
use lumo_core::scene::{EnvSource, Scene};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// A worker at work and its handlers; dropping it stops the worker.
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

fn rgb(image: &Image) -> Vec<f32> {
    image.pixels.iter().flat_map(|p| p.to_array()).collect()
}

/// A message for `job` carrying `image` as `{name, width, height, rgb}`.
fn image_message(job: &str, name: &str, image: &Image) -> js_sys::Object {
    let m = js_sys::Object::new();
    set(&m, "job", &job.into());
    set(&m, "name", &name.into());
    set(&m, "width", &(image.width as u32).into());
    set(&m, "height", &(image.height as u32).into());
    set(&m, "rgb", &js_sys::Float32Array::from(&rgb(image)[..]).into());
    m
}

/// Start web/worker.js on `msg`: `on_reply` gets every answer but
/// `{error}`, `on_fail` the error line (the worker's or a failed start's).
/// None: no worker could start (on_fail not called).
fn start(
    msg: &js_sys::Object,
    on_reply: impl FnMut(JsValue) + 'static,
    on_fail: impl FnMut(String) + 'static,
) -> Option<Running> {
    let opts = web_sys::WorkerOptions::new();
    opts.set_type(web_sys::WorkerType::Module);
    let worker = web_sys::Worker::new_with_options("./worker.js", &opts).ok()?;
    let fail = Rc::new(RefCell::new(on_fail));
    let (f1, f2) = (fail.clone(), fail);
    let mut on_reply = on_reply;
    let on_message = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
        let data = e.data();
        match get(&data, "error") {
            Some(err) => (f1.borrow_mut())(js_line(err)),
            None => on_reply(data),
        }
    });
    let on_error = Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |e: web_sys::ErrorEvent| {
        (f2.borrow_mut())(format!("the bake worker (worker.js) failed: {}", e.message()));
    });
    worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
    worker.post_message(msg).ok()?;
    Some(Running {
        worker,
        _on_message: on_message,
        _on_error: on_error,
    })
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

/// The bake for an engine in a worker; where none can start, here (the
/// page waits) and `None`.
pub(crate) fn export(
    t: Target,
    source: &EnvSource,
    done: Arc<AtomicU32>,
    tx: Sender<Result<String, String>>,
) -> Result<Option<Running>, String> {
    let (builtin, name, image) = match source {
        EnvSource::Builtin(n) => (n.as_str(), "", None),
        EnvSource::Image { name, image } => ("", name.as_str(), Some(image.clone())),
        EnvSource::File(p) => return Err(format!("{}: a page bakes the maps it was given", p.display())),
    };
    let msg = match &image {
        Some(img) => image_message("export", name, img),
        None => {
            let m = js_sys::Object::new();
            set(&m, "job", &"export".into());
            set(&m, "builtin", &builtin.into());
            m
        }
    };
    set(&msg, "target", &t.name().into());
    let (d, tx_fail, tx_here) = (done.clone(), tx.clone(), tx.clone());
    let on_reply = move |data: JsValue| {
        if let Some(p) = get(&data, "progress").and_then(|v| v.as_f64()) {
            d.store((p.clamp(0.0, 1.0) * 1e6) as u32, Ordering::Relaxed);
        } else if let (Some(name), Some(zip)) = (get(&data, "name").and_then(|n| n.as_string()), get(&data, "zip")) {
            d.store(1_000_000, Ordering::Relaxed);
            let _ = tx.send(downloaded(&name, &js_sys::Uint8Array::new(&zip).to_vec()));
        }
    };
    let on_fail = move |e: String| {
        let _ = tx_fail.send(Err(e));
    };
    if let Some(r) = start(&msg, on_reply, on_fail) {
        return Ok(Some(r));
    }
    web_sys::console::warn_1(&"lumo-web: no worker for the bake; the page waits for it".into());
    let (w, h, px) = image.map_or((0, 0, Vec::new()), |i| (i.width, i.height, rgb(&i)));
    let r = bake_zip(t.name(), builtin, name, w, h, &px, &|f| {
        done.store((f * 1e6) as u32, Ordering::Relaxed)
    });
    let _ = tx_here.send(r.and_then(|(name, zip)| downloaded(&name, &zip)));
    Ok(None)
}

/// The prefiltered mode's map bake of `env` in a worker, its answer made
/// into `scene`'s IBL and sent on `tx`. Where no worker can start, or it
/// fails, the bake runs here (the page waits) — one path to an image
/// either way.
pub(crate) fn bake_ibl(
    env: Arc<Environment>,
    scene: Scene,
    tx: Sender<lumo_core::estimate::prefiltered::PrefilteredIbl>,
) -> Option<Running> {
    let msg = image_message("map", "environment", env.equirect.image());
    let here = {
        let (env, scene, tx) = (env.clone(), scene.clone(), tx.clone());
        move |why: String| {
            web_sys::console::warn_1(&format!("lumo-web: the IBL bake runs on the page ({why})").into());
            let _ = tx.send(lumo_cpu::bake::bake_ibl(&scene, &env, &|_| {}));
        }
    };
    let on_reply = {
        let (env, here) = (env.clone(), here.clone());
        move |data: JsValue| {
            let Some(map) = get(&data, "map") else { return };
            let values = js_sys::Float32Array::new(&map).to_vec();
            match lumo_cpu::bake::BakedMap::from_f32s(&values) {
                Ok(m) => {
                    let _ = tx.send(m.into_ibl(&scene, env.rotation_deg(), env.intensity));
                }
                Err(e) => here.clone()(e),
            }
        }
    };
    let running = start(&msg, on_reply, here.clone());
    if running.is_none() {
        here("no worker".into());
    }
    running
}
