//! The browser page around the canvas: its URL (a link's state, read at start and written back
//! with `history.replaceState`), the clipboard, and downloads. Failures are the page's (a browser
//! that refuses the clipboard, say) and come back as messages, never panics.

use wasm_bindgen::JsCast;

fn window() -> Result<web_sys::Window, String> {
    web_sys::window().ok_or_else(|| "no browser window".to_string())
}

/// The page's address with `query` in place of its own.
pub fn address_with(query: &str) -> Result<String, String> {
    let location = window()?.location();
    let origin = location.origin().map_err(|_| "the page has no origin".to_string())?;
    let path = location.pathname().map_err(|_| "the page has no path".to_string())?;
    Ok(format!("{origin}{path}{query}"))
}

/// Replaces the page's query without reloading or adding a history entry.
pub fn replace_query(query: &str) -> Result<(), String> {
    let history = window()?.history().map_err(|_| "no history".to_string())?;
    let url = address_with(query)?;
    history
        .replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&url))
        .map_err(|e| format!("the page's address was not updated: {e:?}"))
}

/// Puts `text` on the clipboard (the browser may ask or refuse; the text is shown either way, and
/// a refusal is caught rather than left as an unhandled rejection).
pub fn copy(text: &str) -> Result<(), String> {
    let promise = window()?.navigator().clipboard().write_text(text);
    let refused = wasm_bindgen::closure::Closure::<dyn FnMut(wasm_bindgen::JsValue)>::new(|_| {
        bevy::log::info!("empowernav the browser kept the clipboard closed; copy the link from the panel");
    });
    let _ = promise.catch(&refused);
    // One small closure per copy, alive until the promise settles.
    refused.forget();
    Ok(())
}

/// Offers `bytes` as a download named `name`.
pub fn download(name: &str, mime: &str, bytes: &[u8]) -> Result<(), String> {
    let failed = |what: &str| format!("the download of {name} failed: {what}");
    let array = js_sys::Uint8Array::from(bytes);
    let parts = js_sys::Array::of1(&array);
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)
        .map_err(|_| failed("no blob"))?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|_| failed("no object URL"))?;
    let document = window()?.document().ok_or_else(|| failed("no document"))?;
    let anchor: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(|_| failed("no link element"))?
        .dyn_into()
        .map_err(|_| failed("not a link element"))?;
    anchor.set_href(&url);
    anchor.set_download(name);
    anchor.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(())
}
