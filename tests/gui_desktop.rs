//! The desktop visualiser under Xvfb (software Vulkan): it runs, steps, takes its own screenshot
//! and exits; the screenshot shows the robot and coloured humans. Needs `xvfb-run` (.ci/run
//! installs it) and the `gui` feature: `cargo test --test gui_desktop`.
#![cfg(feature = "gui")]

use std::path::Path;
use std::process::Command;

/// Where a screenshot goes: `$EMPOWERNAV_SCREENSHOTS` (docs/screenshots.sh sets it to docs/ to
/// refresh the README's pictures), else a folder under the target folder, so a test run leaves the
/// checkout as it was.
fn shot_file(name: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let folder = match std::env::var_os("EMPOWERNAV_SCREENSHOTS") {
        Some(folder) => root.join(folder),
        None => Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshots"),
    };
    std::fs::create_dir_all(&folder).unwrap();
    folder.join(name)
}

/// Runs `empowernav ARGS --screenshot SHOT` under Xvfb from `cwd`; the screenshot, once the app
/// exited cleanly.
fn screenshot(args: &[&str], shot: &Path, cwd: &Path) -> image::RgbImage {
    screenshot_and_log(args, shot, cwd).0
}

/// As [`screenshot`], with the app's log.
fn screenshot_and_log(args: &[&str], shot: &Path, cwd: &Path) -> (image::RgbImage, String) {
    let _ = std::fs::remove_file(shot);
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x860x24"])
        .arg(env!("CARGO_BIN_EXE_empowernav"))
        .args(args)
        .arg("--screenshot")
        .arg(shot)
        .current_dir(cwd)
        .output()
        .expect("xvfb-run should start (apt install xvfb xauth mesa-vulkan-drivers)");
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success() && !log.contains("panicked"), "{args:?}: {log}");
    (image::open(shot).expect("a PNG screenshot").to_rgb8(), log)
}

/// Pixels near `colour` (within `tolerance` per channel).
fn near(image: &image::RgbImage, colour: [i32; 3], tolerance: i32) -> usize {
    image
        .pixels()
        .filter(|p| {
            let [r, g, b] = p.0.map(i32::from);
            (r - colour[0]).abs() <= tolerance
                && (g - colour[1]).abs() <= tolerance
                && (b - colour[2]).abs() <= tolerance
        })
        .count()
}

/// Saturated pixels: agents, the legend, the plots (backgrounds and panels are grey).
fn saturated(image: &image::RgbImage) -> usize {
    image
        .pixels()
        .filter(|p| {
            let [r, g, b] = p.0.map(i32::from);
            r.max(g).max(b) - r.min(g).min(b) > 80
        })
        .count()
}

#[test]
fn the_desktop_app_draws_agents_and_takes_its_screenshot() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let shot = shot_file("screenshot-desktop.png");
    let _ = std::fs::remove_file(&shot);
    let started = std::time::Instant::now();
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x860x24"])
        .arg(env!("CARGO_BIN_EXE_empowernav"))
        .args(["gui", "--frames", "150", "--screenshot"])
        .arg(&shot)
        .current_dir(&dir)
        .output()
        .expect("xvfb-run should start (apt install xvfb xauth mesa-vulkan-drivers)");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the app failed: {log}");
    assert!(!log.contains("panicked"), "{log}");
    eprintln!("150 frames and a screenshot in {:.1} s", started.elapsed().as_secs_f64());

    let image = image::open(&shot).expect("a PNG screenshot").to_rgb8();
    let (mut robot, mut coloured) = (0usize, 0usize);
    let mut colours = std::collections::HashSet::new();
    for p in image.pixels() {
        let [r, g, b] = p.0.map(i32::from);
        colours.insert((r, g, b));
        // The robot's blue, opaque (visible to humans) or pale over the background (invisible).
        let near = |c: [i32; 3]| (r - c[0]).abs() < 20 && (g - c[1]).abs() < 20 && (b - c[2]).abs() < 20;
        if near([31, 120, 217]) || near([149, 189, 230]) {
            robot += 1;
        }
        if r.max(g).max(b) - r.min(g).min(b) > 80 {
            coloured += 1;
        }
    }
    eprintln!("{} colours, {robot} robot pixels, {coloured} saturated pixels", colours.len());
    assert!(colours.len() > 50, "the window is blank");
    assert!(robot > 50, "the robot is drawn");
    assert!(coloured > 500, "the humans (coloured by empowerment) are drawn");
}

#[test]
fn the_layout_follows_a_resized_window() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let shot = tmp.path().join("resized.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x860x24"])
        .arg(env!("CARGO_BIN_EXE_empowernav"))
        .args(["gui", "--frames", "80", "--resize", "900x640", "--screenshot"])
        .arg(&shot)
        .current_dir(&dir)
        .output()
        .expect("xvfb-run should start");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !log.contains("panicked"), "{log}");
    let image = image::open(&shot).expect("a PNG screenshot").to_rgb8();
    assert_eq!(image.dimensions(), (900, 640), "the window was resized");
    let coloured = image.pixels().filter(|p| {
        let [r, g, b] = p.0.map(i32::from);
        r.max(g).max(b) - r.min(g).min(b) > 80
    });
    assert!(coloured.count() > 300, "agents are still drawn after the resize");
}

#[test]
fn compare_mode_draws_four_panes_with_their_robots_and_humans() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = ["gui", "--compare", "orca,sarl,sac,none", "--seed", "1003", "--frames", "150"];
    let image = screenshot(&args, &shot_file("screenshot-compare.png"), dir);
    // The panes' borders, one colour each (see `compare_view::pane_colour`), and robots in 3 of 4.
    for (pane, colour) in [[31, 119, 180], [255, 127, 14], [44, 160, 44], [148, 103, 189]].iter().enumerate()
    {
        let n = near(&image, *colour, 6);
        assert!(n > 400, "pane {pane}'s border is drawn ({n} pixels)");
    }
    assert!(near(&image, [31, 120, 217], 12) > 60, "robots are drawn");
    assert!(saturated(&image) > 2000, "humans are drawn in every pane");
}

#[test]
fn a_replay_opens_an_evaluated_episode_with_its_table() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    // Run from the results' folder, so the screenshot names it as a user would ("sarl").
    let models = dir.join("assets/models");
    let o = Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(["eval", "--policy", "sarl", "--episodes", "12", "--baseline", "--out", "sarl"])
        .arg("--empowerment-model")
        .arg(models.join("empowerment"))
        .arg("--models")
        .arg(&models)
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let models = models.to_str().unwrap();
    let args =
        ["gui", "--replay", "sarl", "--models", models, "--case", "7", "--select", "0", "--frames", "120"];
    let image = screenshot(&args, &shot_file("screenshot-replay.png"), tmp.path());
    let robot = near(&image, [31, 120, 217], 19) + near(&image, [149, 189, 230], 19);
    assert!(robot > 50, "the replayed robot is drawn");
}

#[test]
fn a_controlled_human_shows_what_it_feels_like() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = ["gui", "--control", "1", "--seed", "1003", "--frames", "120"];
    let image = screenshot(&args, &shot_file("screenshot-be-the-human.png"), dir);
    assert!(saturated(&image) > 500, "the scene and the teaching view are drawn");
}

#[test]
fn a_lesson_opens_with_its_text_and_its_human_selected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let image =
        screenshot(&["gui", "--lesson", "1", "--frames", "90"], &shot_file("screenshot-lesson.png"), dir);
    assert!(saturated(&image) > 500, "the lesson's scene is drawn");
    let o = Command::new(env!("CARGO_BIN_EXE_empowernav")).args(["gui", "--lesson", "9"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "no lesson 9");
}

#[test]
fn a_scene_file_and_a_link_open_in_the_window() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene.json");
    std::fs::write(
        &scene,
        r#"{ "format": "empowernav-scene/1", "seed": 7,
             "robot": { "position": [0, -4], "goal": [0, 4], "radius": 0.3, "v_pref": 1 },
             "humans": [ { "position": [-3, 0.5], "goal": [3, 0.5], "radius": 0.3, "v_pref": 1 },
                         { "position": [3, -0.5], "goal": [-3, -0.5], "radius": 0.3, "v_pref": 1 },
                         { "position": [0.4, 3], "goal": [0.4, -3], "radius": 0.3, "v_pref": 1 } ] }"#,
    )
    .unwrap();
    let shot = shot_file("screenshot-scene-and-link.png");
    let link = "?policy=linear&visible=1&step=6";
    let args = ["gui", "--frames", "60", "--scene", scene.to_str().unwrap(), "--link", link];
    let (image, log) = screenshot_and_log(&args, &shot, &dir);
    // The link kept the scene file's scene (it names none) and paused at its step.
    let opened =
        log.lines().find_map(|l| l.split("empowernav link opened ").nth(1)).expect("the link is logged");
    assert!(opened.starts_with("?policy=linear&scenario=circle&visible=1&seed=7&step=6&scene="), "{opened}");
    assert!(log.contains("first frame (simulation step 6)"), "{log}");
    assert!(near(&image, [31, 120, 217], 20) > 50, "the robot is drawn opaque (visible to the humans)");
    assert!(saturated(&image) > 500, "the humans are drawn");
}

#[test]
fn an_onnx_policy_opens_beside_sac_in_compare_mode() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let example = format!("onnx:{}", empowernav::policy::onnx_policy::EXAMPLE_FILE);
    let args = [
        "gui",
        "--policy",
        &example,
        "--compare",
        "sac,onnx:straight-up",
        "--seed",
        "1003",
        "--frames",
        "150",
    ];
    let (image, log) = screenshot_and_log(&args, &shot_file("screenshot-onnx-compare.png"), dir);
    assert!(!log.contains("unavailable"), "{log}");
    for (pane, colour) in [[31, 119, 180], [255, 127, 14]].iter().enumerate() {
        let n = near(&image, *colour, 6);
        assert!(n > 400, "pane {pane}'s border is drawn ({n} pixels)");
    }
    assert!(near(&image, [31, 120, 217], 12) > 30, "both robots are drawn");
}

#[test]
fn switching_the_measure_recolours_the_humans_and_the_reach_drawing_shows_a_human_s_options() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let scene = dir.join("assets/scenes/validity/lone-walker.json");
    let shot = |measure: &str| {
        let link = format!("?measure={measure}&step=6");
        let args =
            ["gui", "--frames", "60", "--scene", scene.to_str().unwrap(), "--select", "0", "--link", &link];
        screenshot(&args, &out.join(format!("screenshot-measure-{measure}.png")), dir)
    };
    // A lone walker: reach is the top of its scale (yellow), map_exact the bottom (dark purple).
    let (yellow, purple) = ([253, 231, 37], [68, 1, 84]);
    let reach = shot("reach");
    let map_exact = shot("map_exact");
    let (reach_yellow, map_yellow) = (near(&reach, yellow, 30), near(&map_exact, yellow, 30));
    let (reach_purple, map_purple) = (near(&reach, purple, 30), near(&map_exact, purple, 30));
    eprintln!("yellow {reach_yellow} vs {map_yellow}, purple {reach_purple} vs {map_purple}");
    assert!(reach_yellow > map_yellow + 150, "reach colours the lone walker yellow");
    assert!(map_purple > reach_purple + 150, "map_exact colours it dark");
    // The teaching view draws its 33 held actions: green dots where they run free.
    let green = near(&reach, [40, 160, 70], 20);
    assert!(green > 300, "the reach drawing is shown ({green} green pixels)");
}

#[test]
fn without_a_display_gui_says_what_is_missing_and_exits_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_empowernav"))
        .args(["gui", "--frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{log}");
    assert!(log.contains("DISPLAY nor WAYLAND_DISPLAY") && !log.contains("panicked"), "{log}");
}

#[test]
fn a_scenario_with_walls_draws_them_under_the_crowd() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let wall = empowernav::palette::WALL_RGB8.map(i32::from);
    // Wall-coloured pixels in the scene's part of the window (right of the side panel, above the
    // plot), where nothing else is that dark grey.
    let in_scene = |image: &image::RgbImage| {
        let scene = image::imageops::crop_imm(image, 300, 0, image.width() - 300, 630).to_image();
        near(&scene, wall, 6)
    };
    let args = ["gui", "--link", "?scenario=doorway&policy=orca&visible=1&case=2", "--frames", "90"];
    let (image, log) = screenshot_and_log(&args, &shot_file("screenshot-doorway.png"), dir);
    assert!(log.contains("scenario=doorway"), "{log}");
    // Two wall segments across the scene, 0.1 m thick: hundreds of wall-coloured pixels.
    let n = in_scene(&image);
    assert!(n > 800, "the doorway's walls are drawn ({n} pixels)");
    assert!(near(&image, [31, 120, 217], 20) > 50, "the robot is drawn");
    // The open floor has none.
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshot-open.png");
    let open = screenshot(&["gui", "--link", "?scenario=circle&case=2", "--frames", "60"], &shot, dir);
    let m = in_scene(&open);
    assert!(m < n / 10, "no walls on the open floor ({m} pixels against {n})");
    // Lesson 6 opens on its doorway, walls drawn; compare mode's panes draw them too.
    let lesson = screenshot(
        &["gui", "--lesson", "6", "--frames", "60"],
        &shot_file("screenshot-lesson-doorway.png"),
        dir,
    );
    let walls = in_scene(&lesson);
    assert!(walls > 600, "the doorway lesson's walls ({walls} pixels)");
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshot-compare-doorway.png");
    let compare = screenshot(
        &["gui", "--link", "?scenario=doorway&compare=orca,none&case=2", "--frames", "60"],
        &shot,
        dir,
    );
    let walls = in_scene(&compare);
    assert!(walls > 400, "the doorway's walls in both panes ({walls} pixels)");
}
