//! The visualiser in the browser: `web/build.sh` builds this for wasm32 (the shipped models are
//! compiled in; see `LiveModels::embedded`).

fn main() {
    empowernav::gui::run(empowernav::gui::GuiOptions::default());
}
