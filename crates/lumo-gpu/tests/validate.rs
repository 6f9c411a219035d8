//! Every WGSL module, alone with its dependencies and all together, parses
//! and validates under naga (no GPU needed); the prelude's constants are
//! the Rust values bit for bit.

use lumo_gpu::shaders::{self, ConstValue, Module};
use naga::{Expression, Literal};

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
    let (module, _) = shaders::validate(&shaders::prelude()).expect("prelude validates");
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
        find("DIELECTRIC_F0"),
        ConstValue::F32(lumo_core::material::DIELECTRIC_F0)
    );
}
