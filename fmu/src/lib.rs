//! hotpress-fmu: the FMI 2.0 and 3.0 co-simulation export of the hotpress
//! solvers (a cdylib with every fmi2* and fmi3* function, and an rlib for
//! tests).
//!
//! Layers: `variables` (the one table per model from which values are served
//! and modelDescription.xml is written), `model` (the trait an adapter
//! implements: no FMI in it), `chain` (the adapter of the particle chain), `rod` (the continuum rod),
//! `bed` (the scene FMU: any scene's bed, its table made from the scene),
//! `instance` (version-independent instance core: values, checks, states),
//! `fmi2` / `fmi3` (the C ABI and each standard's state machine),
//! `model_description`, `state_bytes`, `logging`, `resources`.
//!
//! One binary serves every model: Instantiate picks the model whose GUID /
//! instantiation token matches. The packer (`hotpress fmu`) loads this
//! library and asks it for the model descriptions through
//! [`hotpress_fmu_model_description`], so the XML in an .fmu always comes
//! from the binary packed beside it.

pub mod bed;
pub mod chain;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod logging;
pub mod model;
pub mod model_description;
pub mod resources;
pub mod rod;
pub mod state_bytes;
pub mod variables;

use std::os::raw::{c_char, c_int};

/// Names of the exported models, separated by spaces, NUL-terminated (for the packer).
#[no_mangle]
pub extern "C" fn hotpress_fmu_models() -> *const c_char {
    c"hotpress_chain hotpress_rod".as_ptr()
}

/// Writes modelDescription.xml of `model` for FMI `fmi` (2 or 3) into
/// `buf` (capacity `cap`, not NUL-terminated) and returns its length in
/// bytes; -1 for an unknown model or version, or a panic. Call with a null
/// `buf` to learn the length.
///
/// # Safety
/// `model` is a NUL-terminated string; `buf` is null or points to `cap` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn hotpress_fmu_model_description(model: *const c_char, fmi: c_int, buf: *mut u8, cap: usize) -> isize {
    std::panic::catch_unwind(|| {
        if model.is_null() || !(fmi == 2 || fmi == 3) {
            return -1;
        }
        let Ok(name) = std::ffi::CStr::from_ptr(model).to_str() else {
            return -1;
        };
        let Some(info) = model::find(name) else {
            return -1;
        };
        let (xml, _) = model_description::generate(info, fmi as u32);
        if !buf.is_null() && cap >= xml.len() {
            std::ptr::copy_nonoverlapping(xml.as_ptr(), buf, xml.len());
        }
        xml.len() as isize
    })
    .unwrap_or(-1)
}

/// Writes modelDescription.xml of the scene FMU for the scene file `scene`
/// (a NUL-terminated path) and FMI `fmi` into `buf` (capacity `cap`) and
/// returns its length; on failure returns -1 and writes the reason (UTF-8,
/// truncated to `err_cap`, not NUL-terminated) into `err`, its length into
/// `*err_len`. Call with a null `buf` to learn the length.
///
/// # Safety
/// `scene` is a NUL-terminated string; `buf` is null or points to `cap`
/// writable bytes; `err` is null or points to `err_cap` writable bytes;
/// `err_len` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn hotpress_fmu_scene_description(
    scene: *const c_char,
    fmi: c_int,
    buf: *mut u8,
    cap: usize,
    err: *mut u8,
    err_cap: usize,
    err_len: *mut usize,
) -> isize {
    let r = std::panic::catch_unwind(|| -> Result<String, String> {
        if scene.is_null() || !(fmi == 2 || fmi == 3) {
            return Err(format!("bad arguments (scene path null or FMI version {fmi} not 2 or 3)"));
        }
        let path = std::ffi::CStr::from_ptr(scene).to_str().map_err(|e| e.to_string())?;
        let info = bed::info_for_scene_file(std::path::Path::new(path))?;
        Ok(model_description::generate(info, fmi as u32).0)
    })
    .unwrap_or_else(|_| Err("internal error (caught panic)".into()));
    match r {
        Ok(xml) => {
            if !buf.is_null() && cap >= xml.len() {
                std::ptr::copy_nonoverlapping(xml.as_ptr(), buf, xml.len());
            }
            xml.len() as isize
        }
        Err(m) => {
            let n = m.len().min(err_cap);
            if !err.is_null() {
                std::ptr::copy_nonoverlapping(m.as_ptr(), err, n);
            }
            if !err_len.is_null() {
                *err_len = n;
            }
            -1
        }
    }
}
