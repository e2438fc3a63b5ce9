//! The visualiser in the browser: `web/build.sh` builds this for wasm32 (the shipped models are
//! compiled in; see `LiveModels::embedded`). The page's query opens compare mode, as the desktop's
//! flags do: `?compare=orca,sarl,sac,none&seed=1003`.

fn main() {
    let mut options = empowernav::gui::GuiOptions::default();
    #[cfg(target_arch = "wasm32")]
    {
        let query = web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
        for pair in query.trim_start_matches('?').split('&') {
            match pair.split_once('=') {
                Some(("compare", list)) => {
                    options.compare = empowernav::live::compare::PaneRobot::parse_list(list).ok();
                }
                Some(("seed", seed)) => options.seed = seed.parse().ok(),
                // A number that names no lesson is ignored.
                Some(("lesson", n)) => {
                    options.lesson = n.parse().ok().filter(|&n| empowernav::live::lessons::lesson(n).is_ok());
                }
                _ => {}
            }
        }
    }
    empowernav::gui::run(options);
}
