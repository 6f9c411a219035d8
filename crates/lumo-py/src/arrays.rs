//! numpy arrays ↔ lumo's images: float32, C-contiguous, (H, W, 3) rows top
//! first — the layout lumo's `Image` has, so each direction is one copy.

use crate::{lumo_err, OrLumo};
use lumo_core::environment::cube::CubeLevel;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArray4, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// The most texels an input array may hold, checked before anything is
/// copied: the file loaders' bound (lumo_io::limits, a 16384 × 8192
/// equirect), so an array and a file of the same map are both accepted.
pub use lumo_io::limits::MAX_TEXELS;

/// What an array is, for error messages: "float64 array of shape (4, 4)".
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let dtype = obj
        .getattr("dtype")
        .map(|d| d.to_string())
        .unwrap_or_else(|_| "no dtype".into());
    let shape = obj
        .getattr("shape")
        .map(|s| s.to_string())
        .unwrap_or_else(|_| obj.get_type().to_string());
    format!("{dtype} array of shape {shape}")
}

/// `obj` as an image: a float32 (H, W, 3) C-contiguous array.
pub fn to_image(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Image> {
    let arr = obj.downcast::<PyArray3<f32>>().map_err(|_| {
        lumo_err(format!(
            "{what}: expected a float32 array of shape (H, W, 3), got a {} (use a.astype(numpy.float32))",
            describe(obj)
        ))
    })?;
    let shape = arr.shape().to_vec();
    let (h, w, c) = (shape[0], shape[1], shape[2]);
    if c != 3 {
        return Err(lumo_err(format!("{what}: expected shape (H, W, 3), got {shape:?}")));
    }
    if w == 0 || h == 0 {
        return Err(lumo_err(format!("{what}: the image is empty ({w}x{h})")));
    }
    if w.saturating_mul(h) > MAX_TEXELS {
        return Err(lumo_err(format!(
            "{what}: {w}x{h} is larger than lumo reads ({MAX_TEXELS} texels)"
        )));
    }
    let ro = arr.readonly();
    let data = ro.as_slice().map_err(|_| {
        lumo_err(format!(
            "{what}: the array is not C-contiguous (use numpy.ascontiguousarray(a))"
        ))
    })?;
    let pixels = data.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    Image::from_pixels(w, h, pixels).ok_or_else(|| lumo_err(format!("{what}: size mismatch")))
}

/// An image as a new (H, W, 3) float32 array.
pub fn from_image<'py>(py: Python<'py>, img: &Image) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let flat: Vec<f32> = img.pixels.iter().flat_map(|p| p.to_array()).collect();
    Ok(Array3::from_shape_vec((img.height, img.width, 3), flat)
        .or_lumo()?
        .into_pyarray(py))
}

/// A cube level as a (6, s, s, 3) array, faces in the KTX2/Vulkan order
/// +X, −X, +Y, −Y, +Z, −Z, rows top first.
pub fn from_level<'py>(py: Python<'py>, level: &CubeLevel) -> PyResult<Bound<'py, PyArray4<f32>>> {
    let s = level.size;
    let flat: Vec<f32> = level
        .faces
        .iter()
        .flat_map(|f| f.iter().flat_map(|p| p.to_array()))
        .collect();
    Ok(Array4::from_shape_vec((6, s, s, 3), flat).or_lumo()?.into_pyarray(py))
}

/// Rows of 3 as an (n, 3) array.
pub fn from_rows<'py>(py: Python<'py>, rows: &[[f32; 3]]) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: Vec<f32> = rows.iter().flatten().copied().collect();
    Ok(Array2::from_shape_vec((rows.len(), 3), flat)
        .or_lumo()?
        .into_pyarray(py))
}
