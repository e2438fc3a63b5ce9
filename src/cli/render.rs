//! `empowernav render`: one episode as an animated GIF, drawn as the visualiser draws it.

use std::path::PathBuf;

use empowernav::experiment::eval::EvalError;
use empowernav::scenario::SeedSpec;

use super::{CliError, SimArgs, check_out_file, config_with, input, measure_parser, onnx_model_of};

/// `empowernav render`'s flags.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    sim: SimArgs,
    /// CrowdNav's test case (seed 1000 + N).
    #[arg(long, default_value_t = 0)]
    case: usize,
    /// A scene file (JSON) instead of the case's scene.
    #[arg(long, conflicts_with_all = ["humans", "scenario", "case"])]
    scene: Option<PathBuf>,
    /// Frame width in pixels, 200..=800.
    #[arg(long, default_value_t = 600)]
    width: u32,
    /// The measure the humans are coloured by: paper, reach or map_exact.
    #[arg(long, default_value = "paper", value_parser = measure_parser)]
    measure: empowernav::empowerment::Measure,
    /// Folder with empowerment/, sarl/, sac/.
    #[arg(long, default_value = "assets/models")]
    models: PathBuf,
    /// Write a PNG of the scene's start instead of the episode's GIF (no episode runs).
    #[arg(long)]
    still: bool,
    /// The GIF (with --still: the PNG) to write.
    #[arg(long)]
    out: PathBuf,
}

pub fn render(args: &RenderArgs) -> Result<(), CliError> {
    use empowernav::experiment::render::{WIDTH_RANGE, render_episode, write_gif};
    // Every input is checked before the episode runs.
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&args.width) {
        return Err(input(format!(
            "--width {} is out of range: allowed {}..={} pixels",
            args.width, WIDTH_RANGE.0, WIDTH_RANGE.1
        )));
    }
    check_out_file("--out", &args.out)?;
    let mut config = config_with(&args.sim)?;
    let scene = match &args.scene {
        Some(path) => {
            empowernav::config::scene::load_scene(path).map_err(|e| input(format!("--scene: {e}")))?
        }
        None => {
            let cases = SeedSpec::CrowdNavTest;
            // checked: --case 18446744073709551615 + 1 would wrap to 0 and pass.
            if args.case.checked_add(1).is_none_or(|n| cases.check(n).is_err()) {
                return Err(input(format!(
                    "--case {} is out of range: allowed 0..={}",
                    args.case,
                    cases.capacity() - 1
                )));
            }
            config.validate().map_err(input)?;
            empowernav::scenario::generate(&config.scenario_spec(), cases.seed(args.case))
                .map_err(|e| input(format!("--case {}: {e}", args.case)))?
        }
    };
    config.scenario.humans = scene.humans.len() as i64;
    config.validate().map_err(input)?;
    if args.still {
        let png = empowernav::picture::episode::scene_png(&scene, config.robot.visible, args.width)
            .map_err(input)?;
        empowernav::store::write_atomic(&args.out, &png).map_err(input)?;
        eprintln!("the start of the scene: {} bytes -> {}", png.len(), args.out.display());
        return Ok(());
    }
    let mut live = empowernav::live::LiveModels::load(&args.models);
    onnx_model_of(&config, &mut live.models)?;
    if let Some(problem) = live.problem(config.robot.policy) {
        return Err(input(format!("--models {}: {problem}", args.models.display())));
    }
    let start = std::time::Instant::now();
    let rendered = render_episode(
        &config,
        &scene,
        &live.models,
        live.paper(!scene.obstacles.is_empty()).cloned(),
        args.width,
        args.measure,
    )
    .map_err(|e| match e {
        // The case the user named (render_episode sees a scene).
        empowernav::experiment::ExperimentError::Eval(EvalError::Policy {
            policy, seed, step, why, ..
        }) if args.scene.is_none() => {
            CliError::Run(EvalError::Policy { policy, case: args.case, seed, step, why }.into())
        }
        e => CliError::Run(e.into()),
    })?;
    write_gif(&args.out, &rendered).map_err(|e| CliError::Run(e.into()))?;
    eprintln!(
        "{} ({} steps, {}): {} frames, {} bytes in {:.1} s -> {}",
        config.robot.policy.name(),
        rendered.steps,
        rendered.outcome,
        rendered.frames,
        rendered.gif.len(),
        start.elapsed().as_secs_f64(),
        args.out.display()
    );
    if let Some(p) = &live.empowerment_problem {
        eprintln!("note: {p} (humans drawn grey)");
    }
    Ok(())
}
