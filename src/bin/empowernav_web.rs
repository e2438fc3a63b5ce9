//! The visualiser in the browser: `web/build.sh` builds this for wasm32 (the shipped models and the
//! font lie beside it, fetched by the page: `store::page`). The page's query is a link (`live::link`): it opens
//! the view it names (`?compare=orca,sarl,sac,none&case=3`, `?lesson=2`, `?policy=sarl&step=20`)
//! and follows the view as it changes.

fn main() {
    let mut options = empowernav::gui::GuiOptions::default();
    #[cfg(target_arch = "wasm32")]
    {
        // Without its font the app can draw no text: a missing or damaged font file stops it
        // here, and the page shows why ("EmpowerNav could not start: ...").
        if let Err(e) = empowernav::store::page::font() {
            wasm_bindgen::throw_str(&e.to_string());
        }
        let query = web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
        let (link, notices) = empowernav::live::link::parse_query(&query);
        options.opening.link = Some(link);
        options.opening.link_notices = notices;
    }
    empowernav::gui::run(options);
}
