//! The font, and the files the web page fetched beside the module (the browser build). web/index.html
//! downloads the estimator's model and the font in parallel with the module, so they are neither
//! compiled in nor holding up compilation, and hands them over as `globalThis.empowernavData`
//! (path -> Uint8Array) before the module starts; the policies' models it fetches only when asked
//! ([`request`], by `live::downloads` when a view first needs one). Each is checked against a digest compiled into
//! the module (a model's `SHA256SUMS`, the font's [`FONT_SHA256`]), as the embedded copies were.

#[cfg(target_arch = "wasm32")]
use std::collections::HashMap;
#[cfg(target_arch = "wasm32")]
use std::sync::Mutex;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen::JsCast;

#[cfg(target_arch = "wasm32")]
use super::ShippedFiles;
use super::StoreError;

/// The page's name for the font (web/build.sh copies `assets/fonts/`'s there).
pub const FONT: &str = "fonts/Ubuntu-Light-derivative-EmpowerNav.ttf";

/// The SHA-256 of `assets/fonts/Ubuntu-Light-derivative-EmpowerNav.ttf` (a native test checks it
/// against the compiled-in copy, so a regenerated font fails there first, not in a browser).
pub const FONT_SHA256: &str = "7ae314905aeaa433b2f72fe018f77b1accd96dacffca07d3f7528256122b38cf";

/// 256-byte blocks: a file's bytes stay aligned for burn to read f32 weights in place (as
/// [`super::Aligned`] keeps the compiled-in ones).
#[cfg(target_arch = "wasm32")]
#[repr(C, align(256))]
#[derive(Clone, Copy)]
struct Block([u8; 256]);

/// Files already taken from the page (each is copied once and kept for the session).
#[cfg(target_arch = "wasm32")]
static TAKEN: Mutex<Option<HashMap<String, &'static [u8]>>> = Mutex::new(None);

/// The bytes of `path` as the page fetched them; the error names the file and who ships it.
#[cfg(target_arch = "wasm32")]
pub fn file(path: &str) -> Result<&'static [u8], StoreError> {
    let mut taken = TAKEN.lock().unwrap_or_else(|e| e.into_inner());
    let taken = taken.get_or_insert_with(HashMap::new);
    if let Some(bytes) = taken.get(path) {
        return Ok(bytes);
    }
    let missing = || StoreError::PageFile {
        path: path.into(),
        problem: failure(path).unwrap_or_else(|| "the page did not fetch it".into()),
    };
    let data = js_sys::Reflect::get(&js_sys::global(), &"empowernavData".into()).map_err(|_| missing())?;
    let array = js_sys::Reflect::get(&data, &path.into())
        .ok()
        .and_then(|v| v.dyn_into::<js_sys::Uint8Array>().ok())
        .ok_or_else(missing)?;
    let len = array.length() as usize;
    let blocks: &'static mut [Block] = Box::leak(vec![Block([0; 256]); len.div_ceil(256)].into_boxed_slice());
    // SAFETY: the leaked blocks hold at least `len` initialised bytes for the rest of the session,
    // and u8 has no alignment demands.
    let bytes: &'static mut [u8] =
        unsafe { std::slice::from_raw_parts_mut(blocks.as_mut_ptr().cast::<u8>(), len) };
    array.copy_to(bytes);
    let bytes: &'static [u8] = bytes;
    taken.insert(path.to_string(), bytes);
    Ok(bytes)
}

/// A property of the page's global object (`globalThis.NAME`), where it is one.
#[cfg(target_arch = "wasm32")]
fn page_global(name: &str) -> Option<wasm_bindgen::JsValue> {
    js_sys::Reflect::get(&js_sys::global(), &name.into()).ok().filter(|v| !v.is_undefined() && !v.is_null())
}

/// Whether the page fetches `path` only when asked ([`request`]; web/index.html's on-demand
/// files: the policies' models, which a visit that never picks them does not download). Natively,
/// never.
pub fn on_demand(path: &str) -> bool {
    #[cfg(target_arch = "wasm32")]
    return page_global("empowernavOnDemand")
        .and_then(|v| v.dyn_into::<js_sys::Array>().ok())
        .is_some_and(|list| list.includes(&path.into(), 0));
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = path;
        false
    }
}

/// Asks the page to download on-demand file `path` (once; [`arrived`] and [`failure`] tell how
/// it went).
pub fn request(path: &str) {
    #[cfg(target_arch = "wasm32")]
    if let Some(fetch) = page_global("empowernavFetch").and_then(|v| v.dyn_into::<js_sys::Function>().ok()) {
        let _ = fetch.call1(&wasm_bindgen::JsValue::NULL, &path.into());
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = path;
}

/// Whether the page holds `path`'s bytes.
pub fn arrived(path: &str) -> bool {
    #[cfg(target_arch = "wasm32")]
    return page_global("empowernavData")
        .is_some_and(|data| js_sys::Reflect::has(&data, &path.into()).unwrap_or(false));
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = path;
        false
    }
}

/// Why the page could not download `path`, where it could not.
pub fn failure(path: &str) -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    return page_global("empowernavFailed")
        .and_then(|failed| js_sys::Reflect::get(&failed, &path.into()).ok())
        .and_then(|v| v.as_string());
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = path;
        None
    }
}

/// The page's name for file `file` of shipped model folder `dir` (web/build.sh puts it there).
pub fn model_path(dir: &str, file: &str) -> String {
    format!("models/{dir}/{file}")
}

/// A shipped model folder as the page fetched it: `data/models/DIR/config.toml` and its weights,
/// with the `SHA256SUMS` compiled in (checked by [`super::load_embedded_model`]).
#[cfg(target_arch = "wasm32")]
pub fn model_files(dir: &str, weights: &str, sums: &'static str) -> Result<ShippedFiles, StoreError> {
    let config_path = model_path(dir, super::CONFIG_FILE);
    let config = file(&config_path)?;
    let config = std::str::from_utf8(config)
        .map_err(|_| StoreError::PageFile { path: config_path.clone(), problem: "not UTF-8 text".into() })?;
    Ok((config, file(&model_path(dir, weights))?, sums))
}

/// The font all text is drawn in, the panels' and the pictures' alike: egui's proportional
/// Ubuntu Light without its TrueType hinting (`web/font.sh` makes it; egui hints it itself), and
/// without egui's emoji, icon and monospace fonts: every byte of it is part of the browser's
/// first download. Compiled in natively; in the browser the page's copy, checked against
/// [`FONT_SHA256`].
pub fn font() -> Result<&'static [u8], StoreError> {
    #[cfg(not(target_arch = "wasm32"))]
    return Ok(include_bytes!("../../assets/fonts/Ubuntu-Light-derivative-EmpowerNav.ttf"));
    #[cfg(target_arch = "wasm32")]
    {
        let bytes = file(FONT)?;
        let found = super::sha256_hex(bytes);
        if found != FONT_SHA256 {
            return Err(StoreError::PageFile {
                path: FONT.into(),
                problem: format!("damaged (its SHA-256 is {found}, this build's font is {FONT_SHA256})"),
            });
        }
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use ab_glyph::{Font, FontRef};

    /// The digest the browser build checks its fetched font against is that of the font natively
    /// compiled in.
    #[test]
    fn the_page_font_digest_is_the_compiled_in_font_s() {
        assert_eq!(super::super::sha256_hex(super::font().unwrap()), super::FONT_SHA256);
    }

    /// The shipped font draws what egui's Ubuntu Light draws: the same characters, each with the
    /// same glyph, advance and outline, the same kerning and line metrics (only the hinting went).
    #[test]
    fn the_font_draws_every_glyph_as_egui_s_ubuntu_light() {
        let ours = FontRef::try_from_slice(super::font().unwrap()).unwrap();
        let egui = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).unwrap();
        assert_eq!(ours.glyph_count(), egui.glyph_count());
        let chars: Vec<(ab_glyph::GlyphId, char)> = egui.codepoint_ids().collect();
        assert!(chars.len() > 1000, "Ubuntu Light maps {} characters", chars.len());
        assert_eq!(ours.codepoint_ids().count(), chars.len());
        for &(id, c) in &chars {
            assert_eq!(ours.glyph_id(c), id, "{c:?}'s glyph");
            assert_eq!(ours.h_advance_unscaled(id), egui.h_advance_unscaled(id), "{c:?}'s advance");
            assert_eq!(
                format!("{:?}", ours.outline(id)),
                format!("{:?}", egui.outline(id)),
                "{c:?}'s outline"
            );
        }
        for a in ('!'..='~').map(|c| egui.glyph_id(c)) {
            for b in ('!'..='~').map(|c| egui.glyph_id(c)) {
                assert_eq!(ours.kern_unscaled(a, b), egui.kern_unscaled(a, b));
            }
        }
        let metrics = |f: &FontRef| (f.ascent_unscaled(), f.descent_unscaled(), f.line_gap_unscaled());
        assert_eq!(metrics(&ours), metrics(&egui));
    }
}
