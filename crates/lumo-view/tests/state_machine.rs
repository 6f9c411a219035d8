//! The viewer's state machine under random event sequences (proptest):
//! loads that succeed and fail, drops of every kind of file, models that
//! open and that do not, mode, sample, exposure and material edits (some
//! invalid), renderer refusals, resizes to any size, camera moves. After
//! every event: no panic, the environment on screen is the last one that
//! loaded, the settings are valid, the scene the renderer would get is one
//! it can draw, every message is one line.

use lumo_core::estimate::Mode;
use lumo_core::scene::{EnvSource, Scene};
use lumo_io::source;
use lumo_view::settings::ViewSettings;
use lumo_view::state::ViewerState;
use proptest::prelude::*;
use std::path::PathBuf;

#[derive(Clone, Debug)]
enum Event {
    /// Type a name in the panel (index into [`Files::names`]).
    Name(usize),
    /// Drop a file on the window (index into [`Files::drops`]).
    Drop(usize),
    /// Wait for the load in flight (a scripted run), or poll once.
    Wait,
    Poll,
    Size(usize, usize),
    Samples(u32, u32),
    Mode(u8, bool),
    Exposure(f32, bool, f32),
    Roughness(usize, f32),
    EnvParams(f32, f32),
    Orbit(f32, f32),
    Reset,
    Select(usize),
}

struct Files {
    names: Vec<String>,
    drops: Vec<PathBuf>,
}

fn files() -> Files {
    let dir = std::env::temp_dir().join(format!("lumo-view-props-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seeds = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let good_hdr = dir.join("good.hdr");
    std::fs::copy(seeds.join("hdr/flat.hdr"), &good_hdr).unwrap();
    let corrupt = dir.join("corrupt.hdr");
    std::fs::write(&corrupt, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999 +X 99999\n").unwrap();
    let truncated = dir.join("truncated.ktx2");
    std::fs::write(&truncated, b"\xABKTX 20\xBB\r\n\x1A\n").unwrap();
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, b"hello").unwrap();
    let broken = dir.join("broken.gltf");
    std::fs::write(&broken, b"{\"asset\":").unwrap();
    let model = seeds.join("gltf/triangles.gltf");
    let p = |p: &PathBuf| p.display().to_string();
    Files {
        names: vec![
            "white".into(),
            "axes".into(),
            "sky".into(),
            "no-such-map".into(),
            p(&good_hdr),
            p(&corrupt),
            p(&truncated),
            "/nonexistent/x.exr".into(),
        ],
        drops: vec![
            good_hdr,
            corrupt,
            truncated,
            notes,
            broken,
            model,
            "/nonexistent/y.glb".into(),
        ],
    }
}

fn any_f32() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(-1.0f32),
        Just(0.0f32),
        -1e3f32..1e3f32,
        any::<f32>()
    ]
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        (0usize..8).prop_map(Event::Name),
        (0usize..7).prop_map(Event::Drop),
        Just(Event::Wait),
        Just(Event::Poll),
        (0usize..40000, 0usize..40000).prop_map(|(w, h)| Event::Size(w, h)),
        (0u32..2000, 0u32..2000).prop_map(|(d, s)| Event::Samples(d, s)),
        (0u8..3, any::<bool>()).prop_map(|(m, p)| Event::Mode(m, p)),
        (any_f32(), any::<bool>(), any_f32()).prop_map(|(e, p, s)| Event::Exposure(e, p, s)),
        (0usize..64, any_f32()).prop_map(|(i, r)| Event::Roughness(i, r)),
        (any_f32(), any_f32()).prop_map(|(r, i)| Event::EnvParams(r, i)),
        (-500f32..500.0, -500f32..500.0).prop_map(|(x, y)| Event::Orbit(x, y)),
        Just(Event::Reset),
        (0usize..64).prop_map(Event::Select),
    ]
}

/// What the test's renderer refuses: a material it cannot draw.
fn drawable(scene: &Scene) -> Result<(), String> {
    for (name, m) in &scene.materials {
        if !(m.roughness.is_finite() && (0.0..=1.0).contains(&m.roughness)) {
            return Err(format!("material {name}: roughness {} outside 0..1", m.roughness));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn no_event_sequence_breaks_the_viewer(events in prop::collection::vec(event(), 1..24)) {
        let f = files();
        let mut s = ViewerState::new(Scene::spheres(), ViewSettings::default());
        s.echo = false;
        let mut shown: EnvSource = s.scene.environment.source.clone();
        for e in events {
            match e.clone() {
                Event::Name(i) => s.request_environment_named(&f.names[i]),
                Event::Drop(i) => s.dropped_file(f.drops[i].clone()),
                Event::Wait => {
                    if s.wait_environment().is_some() {
                        shown = s.scene.environment.source.clone();
                    }
                }
                Event::Poll => {
                    if s.poll_environment().is_some() {
                        shown = s.scene.environment.source.clone();
                    }
                }
                Event::Size(w, h) => s.set_size(w, h),
                Event::Samples(d, sp) => {
                    s.settings.mc.diffuse_samples = d;
                    s.settings.mc.specular_samples = sp;
                    s.settings_changed();
                }
                Event::Mode(m, progressive) => {
                    s.settings.mode = [Mode::Mc, Mode::Reference, Mode::Prefiltered][m as usize];
                    s.settings.progressive = progressive;
                    s.settings_changed();
                }
                Event::Exposure(ev, physical, shutter) => {
                    s.settings.exposure.ev = ev;
                    s.settings.exposure.physical = physical;
                    s.settings.exposure.camera.shutter_s = shutter;
                    s.display_changed();
                }
                Event::Roughness(i, r) => {
                    let n = s.scene.materials.len();
                    if n > 0 {
                        s.scene.materials[i % n].1.roughness = r;
                        s.changes.scene = true;
                    }
                }
                Event::EnvParams(r, i) => {
                    s.scene.environment.rotation_deg = r;
                    s.scene.environment.intensity = i;
                    s.environment_params_changed();
                }
                Event::Orbit(x, y) => {
                    s.orbit.orbit(x, y);
                    s.camera_moved();
                }
                Event::Reset => s.reset_camera(),
                Event::Select(i) => s.selected = Some(i),
            }
            // The renderer's handshake, once per frame as the app does it.
            // A refusal may leave the kept camera to send: the next frame.
            for _ in 0..2 {
                if s.changes.scene {
                    match drawable(&s.scene) {
                        Ok(()) => s.scene_accepted(),
                        Err(why) => s.scene_refused(&why),
                    }
                }
            }
            if s.changes.options {
                s.settings_accepted();
            }
            s.changes.env_params = false;

            // What holds after every event.
            prop_assert_eq!(&s.scene.environment.source, &shown, "after {:?}", e);
            prop_assert_eq!(&s.env_label, &source::label(&shown), "after {:?}", e);
            prop_assert!(s.settings.validate().is_ok(), "after {:?}: {:?}", e, s.settings.validate());
            prop_assert!(s.settings.exposure.exposure().is_ok(), "after {:?}", e);
            prop_assert!(drawable(&s.scene).is_ok(), "after {:?}", e);
            prop_assert!(!s.changes.scene, "after {:?}: a scene left unsent", e);
            prop_assert!((1..=16384).contains(&s.scene.width) && (1..=16384).contains(&s.scene.height));
            let env = &s.scene.environment;
            prop_assert!(env.rotation_deg.is_finite() && env.intensity.is_finite() && env.intensity >= 0.0);
            prop_assert!(s.scene.camera.position.is_finite(), "after {:?}", e);
            let _ = s.selected_material();
            for m in s.messages() {
                prop_assert!(!m.text.contains('\n'), "{:?}", m.text);
            }
        }
        // Whatever was in flight still finishes with an answer.
        if s.wait_environment().is_some() {
            shown = s.scene.environment.source.clone();
        }
        prop_assert_eq!(&s.scene.environment.source, &shown);
        prop_assert!(s.loading().is_none());
    }
}
