//! `empowernav gui`: the visualiser, every flag checked before the window opens; and the default
//! job (`empowernav` alone), which falls back to the experiment where no window can open.

use std::path::{Path, PathBuf};

use empowernav::config::{PolicySpec, RobotPolicyKind};
use empowernav::live::Opening;
use empowernav::policy::LearnedModels;

use super::{CliError, input, onnx_model_of, policy_parser};

/// `empowernav gui`'s flags.
#[derive(clap::Args)]
pub struct GuiArgs {
    /// Folder with empowerment/, sarl/, sac/ (a missing one disables what needs it).
    #[arg(long, default_value = "assets/models")]
    models: PathBuf,
    /// Save a screenshot here after --frames frames, then exit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Frames before the screenshot.
    #[arg(long, default_value_t = 120)]
    frames: u32,
    /// Open the teaching view on this human.
    #[arg(long)]
    select: Option<usize>,
    /// Resize the window to WIDTHxHEIGHT half-way to the screenshot (tests the layout).
    #[arg(long, value_parser = parse_size)]
    resize: Option<(u32, u32)>,
    /// Open compare mode: 2 to 4 panes of orca, linear, sarl, sac, none (no robot).
    #[arg(long, value_name = "PANES", value_parser = empowernav::live::compare::PaneRobot::parse_list)]
    compare: Option<std::vec::Vec<empowernav::live::compare::PaneRobot>>,
    /// The scene's seed (e.g. 1003: CrowdNav's test case 3).
    #[arg(long)]
    seed: Option<u32>,
    /// Open an `eval` or `experiment` output folder: its episodes listed, one re-simulated.
    #[arg(long, value_name = "RESULTS_DIR")]
    replay: Option<PathBuf>,
    /// The robot's policy at start: orca, linear, sarl, sac, or onnx:PATH (an ONNX file, checked
    /// before the window opens; README "Evaluate your own policy"). With --replay: the
    /// episode's policy (default: the folder's first).
    #[arg(long, value_parser = policy_parser)]
    policy: Option<PolicySpec>,
    /// With --replay: the episode's case (default: the first of that policy).
    #[arg(long, requires = "replay")]
    case: Option<usize>,
    /// Be this human from the start (WASD / arrows / a held pointer drive it; Esc releases).
    #[arg(long, value_name = "HUMAN")]
    control: Option<usize>,
    /// Open a guided lesson (1-8).
    #[arg(long, value_parser = lesson_parser)]
    lesson: Option<u8>,
    /// Open a link's view, as the browser's address gives it: '?policy=sarl&case=3&step=20'
    /// (fields: README, "Links"). A value that is not allowed is refused before the window.
    #[arg(long, value_name = "QUERY")]
    link: Option<String>,
    /// Play this scene file (JSON, README "Scene files"), checked before the window opens.
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
}

impl GuiArgs {
    pub fn run(&self) -> Result<(), CliError> {
        let opening = self.opening()?;
        gui(&self.models, self.screenshot.as_deref(), self.frames, opening, self.resize)
    }

    /// What the window opens on, each value checked: a link or scene file that is not allowed,
    /// an ONNX file that does not load or a folder that cannot be replayed is refused here.
    fn opening(&self) -> Result<Opening, CliError> {
        let link = match &self.link {
            Some(query) => {
                let (link, notices) = empowernav::live::link::parse_query(query);
                if !notices.is_empty() {
                    return Err(input(format!("--link: {}", notices.join("; "))));
                }
                Some(link)
            }
            None => None,
        };
        let scene = match &self.scene {
            Some(path) => Some(
                empowernav::config::scene::load_scene(path).map_err(|e| input(format!("--scene: {e}")))?,
            ),
            None => None,
        };
        let mut onnx = LearnedModels::default();
        if let Some(spec) = &self.policy {
            super::load_onnx_into(&mut onnx, spec, "--policy onnx:PATH")?;
        }
        if let Some(link) = &link {
            check_link_onnx(link, &onnx)?;
        }
        let replay = match &self.replay {
            Some(dir) => Some((
                dir.clone(),
                replay_row(dir, &self.models, self.policy.as_ref(), self.case, &mut onnx)?,
            )),
            None => None,
        };
        Ok(Opening {
            select: self.select.or(self.control),
            compare: self.compare.clone(),
            seed: self.seed,
            replay,
            control: self.control,
            lesson: self.lesson.map(usize::from),
            link,
            link_notices: Vec::new(),
            scene,
            policy: self.policy.as_ref().map(|p| p.kind),
            onnx,
        })
    }
}

/// A link may name only the ONNX policies loaded (the one of --policy onnx:PATH).
fn check_link_onnx(link: &empowernav::live::link::Link, onnx: &LearnedModels) -> Result<(), CliError> {
    let panes = link.compare.iter().flatten().filter_map(|p| match p {
        empowernav::live::compare::PaneRobot::Policy(k) => Some(*k),
        _ => None,
    });
    for kind in link.policy.into_iter().chain(panes) {
        if let RobotPolicyKind::Onnx(name) = kind
            && onnx.onnx_model(name).is_none()
        {
            return Err(input(format!(
                "--link: {} is not loaded; add --policy onnx:PATH for its file",
                name.as_str()
            )));
        }
    }
    Ok(())
}

/// `gui --replay DIR [--policy P] [--case N]`: the folder read, its models checked against
/// `--models`, the row found and re-simulated to the same outcome, time and Mean Empowerment.
/// An `eval --policy onnx:PATH` folder's graph is read from the path its config names, unless
/// `--policy onnx:PATH` names it here (it is loaded into `onnx`, for the window too).
fn replay_row(
    dir: &Path,
    models_dir: &Path,
    policy: Option<&PolicySpec>,
    case: Option<usize>,
    onnx: &mut LearnedModels,
) -> Result<usize, CliError> {
    use empowernav::live::replay::ResultsFolder;
    let folder = ResultsFolder::load(dir).map_err(|e| input(format!("--replay: {e}")))?;
    let onnx_file: Vec<&Path> = policy.and_then(|p| p.onnx_file.as_deref()).into_iter().collect();
    folder.check_models(models_dir, &onnx_file).map_err(|e| input(format!("--replay: {e}")))?;
    let row = folder.find(policy.map(|p| p.kind), case, None).map_err(|e| input(format!("--replay: {e}")))?;
    if onnx.get(row.policy).is_none() {
        onnx_model_of(&folder.config, onnx).map_err(|e| input(format!("--replay: {e}")))?;
    }
    let mut live = empowernav::live::LiveModels::load(models_dir);
    live.models.add_onnx_of(onnx);
    let estimator = live.paper(folder.has_walls(row)).cloned();
    folder.replay(row, &live.models, estimator).map_err(|e| input(format!("--replay: {e}")))?;
    Ok(folder.rows.iter().position(|r| r == row).expect("the row is the folder's"))
}

/// `WIDTHxHEIGHT` in 200..=8000 pixels each.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s}: expected WIDTHxHEIGHT, each in 200..=8000 (e.g. 900x600)");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(200..=8000).contains(&w) || !(200..=8000).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Whether a window can open here.
fn has_display() -> bool {
    cfg!(not(target_os = "linux"))
        || std::env::var_os("DISPLAY").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
}

/// `empowernav` alone: the visualiser, or the paper's experiment where no window can open.
pub fn default_job() -> Result<(), CliError> {
    if cfg!(feature = "gui") && has_display() {
        return gui(Path::new("assets/models"), None, 0, Opening::default(), None);
    }
    let config = Path::new("assets/configs/paper.toml");
    if !config.is_file() {
        let here = std::env::current_dir().map(|d| d.display().to_string()).unwrap_or_else(|_| "here".into());
        return Err(input(format!(
            "no {} under {here}: run `empowernav` from the EmpowerNav repository's folder (it reads \
             assets/configs and assets/models), or name them: `empowernav experiment --config FILE --out DIR`",
            config.display()
        )));
    }
    eprintln!("no display (or built without `gui`): running the paper's experiment instead");
    super::experiment::experiment(Some(config), Path::new("results/paper"), true, None, None, None)?;
    eprintln!(
        "the report: results/paper/report.md; the visualiser: `cargo run --release` where a display is \
         (or `web/setup.sh && web/serve.sh` for the browser version)"
    );
    Ok(())
}

#[cfg(feature = "gui")]
fn gui(
    models: &Path,
    screenshot: Option<&Path>,
    frames: u32,
    opening: Opening,
    resize_to: Option<(u32, u32)>,
) -> Result<(), CliError> {
    let capture = screenshot.map(|path| empowernav::gui::CaptureRequest {
        path: path.to_path_buf(),
        frames: frames.max(1),
        resize_to,
    });
    // Without a display bevy's window loop panics ("Failed to build event loop"): say what is
    // missing instead.
    if !has_display() {
        return Err(input(
            "gui needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set. Run it in a desktop session \
             (with a Vulkan, Metal or DX12 driver; on Linux e.g. mesa-vulkan-drivers), or headless under \
             `xvfb-run empowernav gui ...`; `empowernav` alone runs the experiment where there is no display",
        ));
    }
    empowernav::gui::run(empowernav::gui::GuiOptions { models_dir: models.to_path_buf(), capture, opening });
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn gui(
    _models: &Path,
    _screenshot: Option<&Path>,
    _frames: u32,
    _opening: Opening,
    _resize: Option<(u32, u32)>,
) -> Result<(), CliError> {
    Err(input("this build has no visualiser: build with the `gui` feature (the default)"))
}

/// `--lesson`: the number of a built-in lesson (the list is `live::lessons`'s).
fn lesson_parser(value: &str) -> Result<u8, String> {
    let n: usize = value.parse().map_err(|_| format!("{value:?} is not a lesson number"))?;
    empowernav::live::lessons::lesson(n).map(|_| n as u8)
}
