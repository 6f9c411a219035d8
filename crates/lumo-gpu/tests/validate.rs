//! Every WGSL module, alone with its dependencies and all together, parses
//! and validates under naga (no GPU needed); the prelude's constants are
//! the Rust values bit for bit.

use lumo_gpu::shaders::{self, ConstValue, Module, Program};
use naga::{Expression, Literal};
use std::collections::BTreeSet;

#[test]
fn every_module_composition_validates() {
    for m in Module::ALL {
        let src = shaders::compose(&[m]);
        if let Err(e) = shaders::validate(&src) {
            panic!("shaders/{} (with its dependencies) does not validate:\n{e}", m.path());
        }
    }
    shaders::validate(&shaders::library()).unwrap_or_else(|e| panic!("the whole library does not validate:\n{e}"));
}

#[test]
fn dependencies_are_declared() {
    // A module composed with only its declared closure validated above; here
    // also check the closure is ordered and free of duplicates.
    for m in Module::ALL {
        let c = shaders::closure(&[m]);
        assert!(c.windows(2).all(|w| w[0] < w[1]), "{m:?}: {c:?}");
        assert!(c.contains(&m));
    }
}

fn literal_f32(module: &naga::Module, h: naga::Handle<Expression>) -> f32 {
    match module.global_expressions[h] {
        Expression::Literal(Literal::F32(x)) => x,
        ref e => panic!("expected an f32 literal, found {e:?}"),
    }
}

#[test]
fn prelude_constants_equal_the_rust_values() {
    // Chrome's WGSL compiler (Tint) refuses an f32 literal whose decimal
    // value lies beyond f32::MAX even where it would round to it (naga
    // accepts it): every literal's decimal must be in range as written.
    let prelude = shaders::prelude();
    for lit in prelude
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .filter_map(|w| w.strip_suffix('f'))
        .filter_map(|w| w.parse::<f64>().ok())
    {
        assert!(
            lit.abs() <= f32::MAX as f64,
            "prelude literal {lit:e} is beyond f32::MAX as written"
        );
    }
    let (module, _) = shaders::validate(&prelude).expect("prelude validates");
    let expected = shaders::constants();
    assert_eq!(module.constants.len(), expected.len());
    for (name, value) in expected {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name} missing from the prelude"));
        match value {
            ConstValue::F32(x) => {
                let got = literal_f32(&module, c.init);
                assert_eq!(got.to_bits(), x.to_bits(), "{name}: WGSL {got} vs Rust {x}");
            }
            ConstValue::U32(x) => match module.global_expressions[c.init] {
                Expression::Literal(Literal::U32(got)) => assert_eq!(got, x, "{name}"),
                ref e => panic!("{name}: expected a u32 literal, found {e:?}"),
            },
            ConstValue::Vec3(v) => match &module.global_expressions[c.init] {
                Expression::Compose { components, .. } => {
                    let got: Vec<u32> = components.iter().map(|&h| literal_f32(&module, h).to_bits()).collect();
                    assert_eq!(got, v.map(f32::to_bits).to_vec(), "{name}");
                }
                e => panic!("{name}: expected a vec3 constructor, found {e:?}"),
            },
        }
    }
    // The shared constants the brief names, spelled out against lumo-core.
    let find = |n: &str| shaders::constants().into_iter().find(|(k, _)| *k == n).unwrap().1;
    assert_eq!(find("MIN_DOT"), ConstValue::F32(lumo_core::brdf::MIN_DOT));
    assert_eq!(find("MIN_ALPHA"), ConstValue::F32(lumo_core::brdf::MIN_ALPHA));
    assert_eq!(
        find("NEAR_DELTA_ALPHA"),
        ConstValue::F32(lumo_core::estimate::reference::NEAR_DELTA_ALPHA)
    );
}

#[test]
fn every_program_validates() {
    for p in Program::ALL {
        let src = p.source();
        // The shading program's early-depth variant needs the capability
        // wgpu grants with the feature; the plain program validates bare.
        shaders::validate(&src).unwrap_or_else(|e| panic!("{p:?} does not validate:\n{e}"));
    }
    assert!(Module::ALL.iter().enumerate().all(|(i, &m)| m as usize == i));
}

/// The functions an entry point of `module` calls, transitively.
fn reachable(module: &naga::Module) -> BTreeSet<String> {
    use naga::Statement;
    fn calls(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
        for s in block.iter() {
            match s {
                Statement::Call { function, .. } => out.push(*function),
                Statement::Block(b) => calls(b, out),
                Statement::If { accept, reject, .. } => {
                    calls(accept, out);
                    calls(reject, out);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| calls(&c.body, out)),
                Statement::Loop { body, continuing, .. } => {
                    calls(body, out);
                    calls(continuing, out);
                }
                _ => {}
            }
        }
    }
    let mut stack = Vec::new();
    for ep in &module.entry_points {
        calls(&ep.function.body, &mut stack);
    }
    let mut seen = BTreeSet::new();
    while let Some(h) = stack.pop() {
        let f = &module.functions[h];
        if seen.insert(f.name.clone().unwrap_or_default()) {
            calls(&f.body, &mut stack);
        }
    }
    seen
}

/// No dead twin: every function of the library is called by some pipeline
/// (a WGSL function only its parity test calls is a second copy of Rust
/// that nothing on the GPU uses — delete it, git remembers).
#[test]
fn every_library_function_serves_a_pipeline() {
    let mut used = BTreeSet::new();
    for p in Program::ALL {
        let (module, _) = shaders::validate(&p.source()).unwrap_or_else(|e| panic!("{p:?}:\n{e}"));
        used.extend(reachable(&module));
    }
    let mut dead = Vec::new();
    for m in Module::ALL {
        let (module, _) = shaders::validate(&shaders::compose(&[m])).expect("module validates");
        // The functions defined by m itself (its closure's are checked with theirs).
        let own: BTreeSet<String> = module
            .functions
            .iter()
            .filter_map(|(_, f)| f.name.clone())
            .filter(|n| m.source().contains(&format!("fn {n}(")))
            .collect();
        dead.extend(
            own.into_iter()
                .filter(|n| !used.contains(n))
                .map(|n| format!("{} {n}", m.path())),
        );
    }
    assert!(dead.is_empty(), "library functions no pipeline calls: {dead:#?}");
}

/// No dead constant either: every prelude constant is named by some shader.
#[test]
fn every_prelude_constant_is_used() {
    let mut text = String::new();
    for m in Module::ALL {
        text.push_str(m.source());
    }
    for p in Program::ALL {
        for (_, t) in p.files() {
            text.push_str(t);
        }
    }
    // The renderer's variants add the counters' binding at run time.
    let variant = lumo_gpu::renderer::shading_shader_source(true, true).unwrap();
    text.push_str(
        variant
            .strip_prefix(&shaders::prelude())
            .expect("programs start with the prelude"),
    );
    // Tags that are the default arm of a switch over their whole set.
    let default_arms = ["DIFFUSE_LAMBERT", "SHADOWING_COOK_TORRANCE", "CUBE_FACE_NEG_Z"];
    let unused: Vec<&str> = shaders::constants()
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| !default_arms.contains(n))
        .filter(|n| {
            !text
                .match_indices(n)
                .any(|(i, _)| !text[i + n.len()..].starts_with(|c: char| c == '_' || c.is_ascii_alphanumeric()))
        })
        .collect();
    assert!(unused.is_empty(), "prelude constants no shader uses: {unused:?}");
}
