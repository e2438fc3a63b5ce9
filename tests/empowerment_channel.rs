//! The estimator on a channel with a known answer (EMPOWERMENT.md, "How we know it is right"):
//! z' = z + a dt + N(0, s^2 I), a ~ N(0, p^2 I) in d = 2 dimensions has
//! I(a; z' | z) = (d/2) ln(1 + p^2 dt^2 / s^2). The true channel stands in for T, the source is a
//! fixed Gaussian, no squashing; the planning network is trained by maximum likelihood and E_hat
//! must land within 5% of the closed form.

use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use empowernav::empowerment::config::NetworkWidths;
use empowernav::empowerment::model::{Gaussian, PlanningNet};
use empowernav::rng::NoiseRng;

struct Channel {
    p: f64,
    dt: f64,
    s: f64,
}

impl Channel {
    fn closed_form(&self) -> f64 {
        (1.0 + self.p * self.p * self.dt * self.dt / (self.s * self.s)).ln()
    }

    /// n samples (z, z', a) as tensors.
    fn sample(&self, n: usize, rng: &mut NoiseRng, device: &Device) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
        let (mut z, mut z_next, mut a) = (vec![], vec![], vec![]);
        for _ in 0..n * 2 {
            let zi = rng.normal();
            let ai = self.p * rng.normal();
            z.push(zi as f32);
            a.push(ai as f32);
            z_next.push((zi + ai * self.dt + self.s * rng.normal()) as f32);
        }
        let t = |v: Vec<f32>| Tensor::<2>::from_data(TensorData::new(v, [n, 2]), device);
        (t(z), t(z_next), t(a))
    }
}

/// Trains q(a | z, z') and returns E_hat on fresh samples.
fn estimate(channel: &Channel, widths: &NetworkWidths, steps: usize) -> f64 {
    let device = Device::flex().autodiff();
    device.seed(1);
    let sigma_min = 0.01;
    let mut planning = PlanningNet::new(2, widths, &device);
    let mut optimizer = AdamConfig::new().with_epsilon(1e-8).init();
    let mut rng = NoiseRng::new(42);
    for step in 0..steps {
        let (z, z_next, a) = channel.sample(256, &mut rng, &device);
        let loss = planning.forward(z, z_next, sigma_min).log_prob(a).mean().neg();
        let grads = GradientsParams::from_grads(loss.backward(), &planning);
        let lr = if step < steps * 3 / 4 { 1e-3 } else { 2e-4 };
        planning = optimizer.step(lr, planning, grads);
    }
    let device = Device::flex();
    let planning = planning.valid();
    let (z, z_next, a) = channel.sample(20_000, &mut rng, &device);
    let source = Gaussian {
        mean: Tensor::zeros([20_000, 2], &device),
        std: Tensor::ones([20_000, 2], &device).mul_scalar(channel.p),
    };
    let bound = planning.forward(z, z_next, sigma_min).log_prob(a.clone()) - source.log_prob(a);
    f64::from(bound.mean().into_scalar::<f32>())
}

#[test]
fn e_hat_matches_the_closed_form_within_5_percent() {
    let cases = [
        (Channel { p: 1.0, dt: 0.25, s: 0.25 }, "default", NetworkWidths::default()),
        (Channel { p: 1.0, dt: 0.25, s: 0.05 }, "default", NetworkWidths::default()),
        // The wider nets cost 4x the arithmetic: one setting is enough to show they agree.
        (Channel { p: 1.0, dt: 0.25, s: 0.25 }, "van der Heiden", NetworkWidths::van_der_heiden()),
    ];
    for (channel, name, widths) in cases {
        {
            let truth = channel.closed_form();
            let e_hat = estimate(&channel, &widths, 1000);
            let rel = (e_hat - truth).abs() / truth;
            eprintln!(
                "p {} dt {} s {} ({name} widths): E_hat {e_hat:.4} nats, closed form {truth:.4}, off by {:.1}%",
                channel.p,
                channel.dt,
                channel.s,
                rel * 100.0
            );
            assert!(rel < 0.05, "{name}: E_hat {e_hat} vs {truth}");
        }
    }
}
