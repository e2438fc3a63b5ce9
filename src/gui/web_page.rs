//! The browser page around the canvas: its URL (a link's state, read at start and written back
//! with `history.replaceState`), the clipboard, downloads, and files the user gives the page (a
//! file picker and drag-and-drop, for "Load ONNX policy..."). Failures are the page's (a browser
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

/// The page's file input (`#empowernav-onnx-file`, made here if the page has none).
const FILE_INPUT: &str = "empowernav-onnx-file";

/// A file the page was given: its name and bytes, or why it could not be read.
pub type GivenFile = Result<(String, Vec<u8>), String>;

thread_local! {
    /// Files the page was given (picked or dropped), read and waiting for the app: name and bytes,
    /// or why one could not be read.
    static GIVEN: std::cell::RefCell<Vec<GivenFile>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The files given since the last call.
pub fn take_picked_files() -> Vec<GivenFile> {
    GIVEN.with(|g| std::mem::take(&mut *g.borrow_mut()))
}

/// Reads `file` without blocking; its bytes arrive in [`take_picked_files`].
fn read_given(file: web_sys::File) {
    let name = file.name();
    if file.size() > crate::policy::onnx_policy::MAX_FILE_BYTES as f64 {
        let e = format!("{name}: {}", crate::policy::onnx_policy::size_problem(file.size() as u64));
        GIVEN.with(|g| g.borrow_mut().push(Err(e)));
        return;
    }
    let read_name = name.clone();
    let done = wasm_bindgen::closure::Closure::<dyn FnMut(wasm_bindgen::JsValue)>::once(move |buffer| {
        let bytes = js_sys::Uint8Array::new(&buffer).to_vec();
        GIVEN.with(|g| g.borrow_mut().push(Ok((read_name, bytes))));
    });
    let failed = wasm_bindgen::closure::Closure::<dyn FnMut(wasm_bindgen::JsValue)>::once(move |e| {
        GIVEN.with(|g| g.borrow_mut().push(Err(format!("{name}: the browser did not read it: {e:?}"))));
    });
    let _ = file.array_buffer().then2(&done, &failed);
    // Each closure lives until its promise settles (one pair per file given).
    done.forget();
    failed.forget();
}

fn read_all(files: Option<web_sys::FileList>) {
    let Some(files) = files else { return };
    for i in 0..files.length() {
        if let Some(file) = files.get(i) {
            read_given(file);
        }
    }
}

/// Makes the hidden file input and lets the page take dropped files (once, at start).
pub fn listen_for_files() -> Result<(), String> {
    let document = window()?.document().ok_or("no document")?;
    let input: web_sys::HtmlInputElement = match document.get_element_by_id(FILE_INPUT) {
        Some(e) => e.dyn_into().map_err(|_| format!("#{FILE_INPUT} is not an input"))?,
        None => {
            let input: web_sys::HtmlInputElement = document
                .create_element("input")
                .map_err(|_| "no input element")?
                .dyn_into()
                .map_err(|_| "not an input element")?;
            input.set_id(FILE_INPUT);
            input.set_type("file");
            input.set_accept(".onnx");
            input.set_hidden(true);
            document
                .body()
                .ok_or("no page body")?
                .append_child(&input)
                .map_err(|_| "the input was not added")?;
            input
        }
    };
    let picked = input.clone();
    let on_change = wasm_bindgen::closure::Closure::<dyn FnMut(web_sys::Event)>::new(move |_| {
        read_all(picked.files());
        // The same file picked again is a change too.
        picked.set_value("");
    });
    input
        .add_event_listener_with_callback("change", on_change.as_ref().unchecked_ref())
        .map_err(|_| "the file input does not listen")?;
    // Page-long listeners.
    on_change.forget();
    // A drop is only allowed where dragover is cancelled.
    let on_drag =
        wasm_bindgen::closure::Closure::<dyn FnMut(web_sys::DragEvent)>::new(|e: web_sys::DragEvent| {
            e.prevent_default();
        });
    let on_drop =
        wasm_bindgen::closure::Closure::<dyn FnMut(web_sys::DragEvent)>::new(|e: web_sys::DragEvent| {
            e.prevent_default();
            read_all(e.data_transfer().and_then(|d| d.files()));
        });
    for (event, callback) in [("dragover", &on_drag), ("drop", &on_drop)] {
        document
            .add_event_listener_with_callback(event, callback.as_ref().unchecked_ref())
            .map_err(|_| format!("the page does not listen for {event}"))?;
    }
    on_drag.forget();
    on_drop.forget();
    Ok(())
}

/// Opens the browser's file picker (its file arrives in [`take_picked_files`]).
pub fn pick_file() -> Result<(), String> {
    let document = window()?.document().ok_or("no document")?;
    let input: web_sys::HtmlInputElement = document
        .get_element_by_id(FILE_INPUT)
        .ok_or("the page has no file input")?
        .dyn_into()
        .map_err(|_| "not an input element")?;
    input.click();
    Ok(())
}
