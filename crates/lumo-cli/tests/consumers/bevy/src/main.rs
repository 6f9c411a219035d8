//! `bevy-ktx2-loader FILE.ktx2 OUTDIR`: load FILE with Bevy's own KTX2
//! loader (`bevy_image::ktx2::ktx2_buffer_to_image`, as Bevy's
//! `ImageLoader` does for a `.ktx2` asset on a GPU with BC support) and
//! write what Bevy made of it: `OUTDIR/bevy.json` (texture format, size,
//! mip levels, view dimension, data order) and `OUTDIR/bevy.bin` (the
//! image data Bevy uploads). Exit 1 with Bevy's error where it refuses.

use bevy_image::{ktx2_buffer_to_image, CompressedImageFormats};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: bevy-ktx2-loader FILE.ktx2 OUTDIR");
        std::process::exit(2);
    }
    let fail = |what: String| -> ! {
        eprintln!("{}: {what}", args[1]);
        std::process::exit(1)
    };
    let bytes = std::fs::read(&args[1]).unwrap_or_else(|e| fail(e.to_string()));
    let formats = CompressedImageFormats::BC;
    let image = ktx2_buffer_to_image(&bytes, formats, false).unwrap_or_else(|e| fail(format!("Bevy refused it: {e}")));
    let d = &image.texture_descriptor;
    let view = image.texture_view_descriptor.as_ref().and_then(|v| v.dimension);
    let data = image.data.clone().unwrap_or_default();
    let summary = serde_json::json!({
        "format": format!("{:?}", d.format),
        "width": d.size.width,
        "height": d.size.height,
        "layers": d.size.depth_or_array_layers,
        "mips": d.mip_level_count,
        "dimension": format!("{:?}", d.dimension),
        "view": view.map(|v| format!("{v:?}")),
        "order": format!("{:?}", image.data_order),
        "bytes": data.len(),
    });
    let out = Path::new(&args[2]);
    std::fs::create_dir_all(out).unwrap_or_else(|e| fail(e.to_string()));
    std::fs::write(out.join("bevy.json"), summary.to_string()).unwrap_or_else(|e| fail(e.to_string()));
    std::fs::write(out.join("bevy.bin"), data).unwrap_or_else(|e| fail(e.to_string()));
}
