//! The panel's fonts. egui 0.38 draws no text without fonts, and its
//! `default_fonts` feature needs `epaint_default_fonts` 0.38, which this
//! workspace's registry does not carry; the 0.37 crate holds egui's
//! typefaces (Ubuntu Light for text, Hack for monospace, egui's icon font),
//! installed here as epaint 0.38's `FontDefinitions::default` installs its
//! own (without the optional emoji fonts).

use egui::{FontData, FontDefinitions, FontFamily, FontTweak};
use std::sync::Arc;

/// egui's default font set.
pub fn definitions() -> FontDefinitions {
    let mut fonts = FontDefinitions::empty();
    fonts.font_data.insert(
        "Hack".to_owned(),
        Arc::new(FontData::from_static(epaint_default_fonts::HACK_REGULAR)),
    );
    fonts.font_data.insert(
        "Ubuntu-Light".to_owned(),
        Arc::new(FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT)),
    );
    fonts.font_data.insert(
        "egui-icons".to_owned(),
        Arc::new(
            FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    );
    let family = |names: &[&str]| names.iter().map(|n| n.to_string()).collect::<Vec<_>>();
    fonts
        .families
        .insert(FontFamily::Proportional, family(&["Ubuntu-Light", "egui-icons"]));
    fonts
        .families
        .insert(FontFamily::Monospace, family(&["Hack", "Ubuntu-Light", "egui-icons"]));
    fonts
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_family_has_fonts_that_exist() {
        let f = super::definitions();
        for (family, names) in &f.families {
            assert!(!names.is_empty(), "{family:?}");
            for n in names {
                assert!(f.font_data.contains_key(n), "{n}");
            }
        }
    }
}
