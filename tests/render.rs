//! `empowernav render`: a GIF that decodes with one frame per state (start to end), within the
//! width and size limits, drawn in the visualiser's colours; a scene file renders too; bad flags
//! and files exit 2 before any episode runs.

use std::process::Command;

fn empowernav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// The frames of a GIF as RGBA pixels, and its size.
fn decode(bytes: &[u8]) -> (Vec<Vec<u8>>, u16, u16) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(bytes).expect("a GIF");
    let (w, h) = (decoder.width(), decoder.height());
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().expect("a frame decodes") {
        frames.push(frame.buffer.to_vec());
    }
    (frames, w, h)
}

#[test]
fn an_episode_renders_one_frame_per_state_in_the_visualisers_colours() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sarl.gif");
    let o = empowernav(&["render", "--policy", "sarl", "--case", "3", "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let steps: usize = stderr.split(" steps").next().unwrap().rsplit('(').next().unwrap().parse().unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.len() < 5 << 20, "{} bytes", bytes.len());
    let (frames, w, h) = decode(&bytes);
    assert_eq!(frames.len(), steps + 1, "one frame per state, the start included");
    assert!(w <= 800 && h > w, "{w} x {h}: the scene and the legend under it");
    // The robot's pale blue (invisible robot) and the empowerment scale's colours are drawn.
    let count = |f: &[u8], c: [u8; 3]| {
        f.chunks(4).filter(|p| (0..3).all(|k| (i32::from(p[k]) - i32::from(c[k])).abs() < 14)).count()
    };
    let middle = &frames[frames.len() / 2];
    assert!(count(middle, empowernav::palette::ROBOT_HIDDEN_RGB8) > 30, "the robot is drawn");
    let scale: usize = (0..=8).map(|k| count(middle, empowernav::palette::rgb8(k as f32 * 0.5))).sum();
    assert!(scale > 2000, "humans and the legend are on the empowerment scale ({scale} pixels)");
    assert_ne!(frames[0], frames[frames.len() - 1], "the agents move");
}

#[test]
fn a_scene_file_renders_and_bad_inputs_are_refused_before_the_episode() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.json");
    std::fs::write(
        &scene,
        r#"{ "format": "empowernav-scene/1", "seed": 3,
             "robot": { "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1 },
             "humans": [ { "position": [-3, 0], "goal": [3, 0], "radius": 0.3, "v_pref": 1 },
                         { "position": [0, 2], "goal": [0, 2.1], "radius": 0.3, "v_pref": 1 } ] }"#,
    )
    .unwrap();
    let out = dir.path().join("scene.gif");
    let o = empowernav(&[
        "render",
        "--scene",
        scene.to_str().unwrap(),
        "--width",
        "300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (frames, w, _) = decode(&std::fs::read(&out).unwrap());
    assert_eq!(w, 300);
    assert!(frames.len() > 10);
    // The same scene through eval: one episode, its scene in summary.json.
    let run = dir.path().join("eval");
    let o = empowernav(&["eval", "--scene", scene.to_str().unwrap(), "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(run.join("episodes.csv")).unwrap().lines().count(), 2);
    assert!(std::fs::read_to_string(run.join("summary.json")).unwrap().contains("\"scene\""));
    let folder = empowernav::live::replay::ResultsFolder::load(&run).unwrap();
    let m = empowernav::live::LiveModels::load(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"),
    );
    folder.replay(&folder.rows[0], &m.models, m.estimator.clone()).expect("a scene's episode replays");

    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{ "format": "empowernav-scene/1", "robot": { "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1 }, "humans": [ { "position": [0, -4.1], "goal": [3, 0], "radius": 0.3, "v_pref": 1 } ] }"#).unwrap();
    let never = dir.path().join("never.gif");
    for (args, message) in [
        (vec!["render", "--width", "1200"], "--width 1200 is out of range: allowed 200..=800"),
        (vec!["render", "--case", "1000"], "--case 1000 is out of range: allowed 0..=999"),
        (
            vec!["render", "--scene", bad.to_str().unwrap()],
            "humans[0].position = [0.0, -4.1] is out of range: allowed a start clear of robot",
        ),
        (vec!["render", "--scene", "/nonexistent.json"], "cannot read /nonexistent.json"),
        (vec!["render", "--humans", "51"], "--humans 51 is out of range"),
        (vec!["eval", "--scene", scene.to_str().unwrap(), "--episodes", "5"], "a --scene is one episode"),
    ] {
        let mut args = args.clone();
        if args[0] == "render" {
            args.extend(["--out", never.to_str().unwrap()]);
        }
        let o = empowernav(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!never.exists());
    }
}

fn live_models() -> empowernav::live::LiveModels {
    empowernav::live::LiveModels::load(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"),
    )
}

#[test]
fn the_windows_save_gif_draws_every_kept_step_from_the_start() {
    use empowernav::live::export::{GIF_WIDTH, episode_gif_of};
    use empowernav::live::{LiveCommand, LiveTimeline, advance, apply, headless_live_app};
    let mut app = headless_live_app(live_models());
    let world = app.world_mut();
    apply(world, LiveCommand::CrowdNavCase(3)).unwrap();
    advance(world, 3.0);
    let kept = world.resource::<LiveTimeline>().frames.len();
    assert_eq!(kept, 13, "the start and 12 steps");
    let (gif, frames) = episode_gif_of(world, 0, GIF_WIDTH).unwrap();
    assert_eq!(frames, kept);
    let (decoded, w, _) = decode(&gif);
    assert_eq!(decoded.len(), kept, "one frame per kept step, the start included");
    assert_eq!(u32::from(w), GIF_WIDTH);
    assert_ne!(decoded[0], decoded[kept - 1]);
    // Out-of-range widths are refused, naming the field.
    let e = episode_gif_of(world, 0, 801).unwrap_err().to_string();
    assert!(e.contains("width = 801") && e.contains("200..=800"), "{e}");
    // Compare mode saves the chosen pane up to its cursor.
    use empowernav::config::RobotPolicyKind;
    use empowernav::live::compare::PaneRobot;
    apply(world, LiveCommand::Compare(vec![PaneRobot::Policy(RobotPolicyKind::SARL), PaneRobot::None]))
        .unwrap();
    for _ in 0..6 {
        apply(world, LiveCommand::Step).ok();
        world.resource_mut::<empowernav::live::compare::CompareMode>().0.as_mut().unwrap().step_forward();
    }
    let (gif, frames) = episode_gif_of(world, 1, GIF_WIDTH).unwrap();
    assert_eq!(frames, 7, "the start and 6 steps of the no-robot pane");
    assert_eq!(decode(&gif).0.len(), 7);
}

#[test]
fn the_plot_saves_as_png_and_svg_with_a_line_per_human_and_the_mean() {
    use empowernav::live::export::plot_of;
    use empowernav::live::{LiveCommand, advance, apply, headless_live_app};
    let mut app = headless_live_app(live_models());
    let world = app.world_mut();
    // Nothing scored yet: refused, not an empty picture.
    let e = plot_of(world, 0).png().unwrap_err().to_string();
    assert!(e.contains("no step has been scored"), "{e}");
    apply(world, LiveCommand::CrowdNavCase(3)).unwrap();
    advance(world, 4.0);
    let plot = plot_of(world, 0);
    assert_eq!(plot.humans.len(), 5);
    assert_eq!(plot.times.len(), 16);
    let svg = plot.svg().unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<polyline").count(), 6, "5 humans and the mean");
    assert!(svg.contains("empowerment (nats)") && svg.contains("orca, 5 humans, seed 1003"));
    let png = plot.png().unwrap();
    let image = image::load_from_memory(&png).expect("a PNG").to_rgb8();
    assert_eq!(image.dimensions(), empowernav::picture::plot::SIZE);
    let black = image.pixels().filter(|p| p.0 == [0, 0, 0]).count();
    assert!(black > 500, "the mean line and the text are drawn ({black} black pixels)");
}

#[test]
fn the_measure_colours_the_gif_on_its_own_scale() {
    let dir = tempfile::tempdir().unwrap();
    // A walker alone in a small view (a big disc): the slow robot stays 5 m away.
    let scene = dir.path().join("alone.json");
    std::fs::write(
        &scene,
        r#"{ "format": "empowernav-scene/1",
             "robot": { "position": [0, -3], "goal": [0, -2.4], "radius": 0.3, "v_pref": 0.1 },
             "humans": [ { "position": [-3, 2], "goal": [3, 2], "radius": 0.3, "v_pref": 1 } ] }"#,
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let render = |measure: &str| {
        let out = dir.path().join(format!("{measure}.gif"));
        let o = empowernav(&[
            "render",
            "--policy",
            "linear",
            "--scene",
            scene,
            "--width",
            "600",
            "--measure",
            measure,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{measure}: {}", String::from_utf8_lossy(&o.stderr));
        decode(&std::fs::read(out).unwrap()).0
    };
    // A lone walker: reach is its scale's top (yellow), map_exact its bottom (dark purple).
    let count = |frames: &[Vec<u8>], rgb: [i32; 3]| {
        frames[5].chunks(4).filter(|p| (0..3).all(|c| (i32::from(p[c]) - rgb[c]).abs() <= 30)).count()
    };
    let (yellow, purple) = ([253, 231, 37], [68, 1, 84]);
    let (reach, map_exact) = (render("reach"), render("map_exact"));
    eprintln!(
        "yellow {} / {}, purple {} / {}",
        count(&reach, yellow),
        count(&map_exact, yellow),
        count(&map_exact, purple),
        count(&reach, purple)
    );
    assert!(count(&reach, yellow) > count(&map_exact, yellow) + 500, "reach: the walker is yellow");
    assert!(count(&map_exact, purple) > count(&reach, purple) + 500, "map_exact: the walker is dark");
    let o =
        empowernav(&["render", "--measure", "options", "--out", dir.path().join("x.gif").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("unknown measure \"options\": allowed one of paper, reach, map_exact")
    );
}
