//! Scratch: a quick SARL training run to size the shipped one.
use empowernav::learn::sarl_training::*;
fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut config = SarlTrainingConfig::default();
    config.imitation.episodes = args[0];
    config.imitation.epochs = args[1];
    config.reinforcement.episodes = args[2];
    config.reinforcement.epsilon_decay = args[2].max(1) * 4 / 10;
    let start = std::time::Instant::now();
    let model = train_sarl(&config, &empowernav::Config::default(), &mut |p| {
        if p.done == p.total || p.done % 100 == 0 {
            eprintln!(
                "{:.0}s {} {}/{} loss {:.5} success {:?}",
                start.elapsed().as_secs_f64(),
                p.phase,
                p.done,
                p.total,
                p.loss,
                p.success_rate
            );
        }
    });
    save_sarl(&model, &config, std::path::Path::new("/tmp/sarl")).unwrap();
    eprintln!("trained in {:.1} s", start.elapsed().as_secs_f64());
}
