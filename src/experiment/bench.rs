//! `empowernav bench`: speed of whole episodes and of one ORCA step, printed as numbers.

use std::time::Instant;

use crate::config::Config;
use crate::experiment::eval::run_cases;
use crate::orca::{Obstacles, OrcaAgent, Simulator, Vector2};
use crate::scenario::generate;

/// Runs `f` repeatedly for about `seconds`; returns (iterations, seconds taken).
fn time_for(seconds: f64, mut f: impl FnMut() -> usize) -> (usize, f64) {
    let start = Instant::now();
    let mut n = 0;
    while start.elapsed().as_secs_f64() < seconds {
        n += f();
    }
    (n, start.elapsed().as_secs_f64())
}

/// `n` agents on a circle of radius 4, each heading to the antipode, after 8 steps of walking
/// (so ORCA has constraints to solve).
fn circle_simulator(n: usize) -> Simulator {
    let agents = (0..n)
        .map(|i| {
            let angle = i as f32 / n as f32 * std::f32::consts::TAU;
            let radius = if n > 40 { 12.0 } else { 4.0 };
            let position = Vector2::new(radius * angle.cos(), radius * angle.sin());
            OrcaAgent {
                position,
                pref_velocity: -position * (1.0 / radius),
                radius: 0.3,
                max_speed: 1.0,
                neighbor_dist: 10.0,
                max_neighbors: 10,
                time_horizon: 5.0,
                time_horizon_obst: 5.0,
                ..Default::default()
            }
        })
        .collect();
    let mut sim = Simulator::new(0.25, agents, Obstacles::default());
    for _ in 0..8 {
        sim.do_step();
    }
    sim
}

/// Prints the benchmark lines.
pub fn run(seconds: f64) {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    println!("empowernav bench ({threads} threads, {seconds} s per line)");
    for humans in [5, 10, 20] {
        let mut config = Config::default();
        config.scenario.humans = humans;
        // Training seeds whose scene can be placed (a crowded circle sometimes jams).
        let spec = config.scenario_spec();
        let cases: Vec<(usize, u32)> = (2000..)
            .filter(|&s| generate(&spec, s).is_ok())
            .take(2000)
            .enumerate()
            .collect();
        for threads in [1, threads] {
            let (n, t) = time_for(seconds, || {
                run_cases(&config, cases.clone(), threads, &|| {}).expect("these scenes place");
                cases.len()
            });
            println!(
                "episodes/s  ORCA robot, {humans:>2} humans, {threads} thread(s): {:>9.0}",
                n as f64 / t
            );
        }
    }
    for agents in [5, 20, 100] {
        let template = circle_simulator(agents);
        let mut sim = template.clone();
        let mut steps = 0;
        let (n, t) = time_for(seconds, || {
            // Re-start from the same state so every step solves the same problem size.
            if steps % 8 == 0 {
                sim = template.clone();
            }
            sim.do_step();
            steps += 1;
            1
        });
        println!(
            "ORCA step   {agents:>3} agents (RVO2 reciprocal):        {:>9.2} us",
            t / n as f64 * 1e6
        );
    }
}
