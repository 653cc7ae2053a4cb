//! The native step against burn's autodiff and burn's Adam on the same network.

use burn::module::ParamId;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};

use super::*;

/// Records and labels of a small batch: smooth-ish inputs with every sign, labels in
/// the reductions' range.
fn batch(samples: usize, records: usize) -> (Vec<Vec<f32>>, Vec<[f32; OUTPUTS]>) {
    let xs = (0..records)
        .map(|r| {
            (0..CHANNELS * samples)
                .map(|i| {
                    let t = i as f32 * 0.013 + r as f32;
                    (t * 1.7).sin() + 0.5 * (t * 0.31 + (i % 7) as f32).cos()
                })
                .collect()
        })
        .collect();
    let labels = (0..records)
        .map(|r| std::array::from_fn(|o| (10 * r + 25 * o) as f32))
        .collect();
    (xs, labels)
}

/// burn's loss and gradient of `model` (on an autodiff device) for the batch, as
/// [`Params`].
fn burn_gradient(
    model: &Cnn,
    xs: &[Vec<f32>],
    labels: &[[f32; OUTPUTS]],
    device: &Device,
) -> (f32, Params, GradientsParams) {
    let samples = xs[0].len() / CHANNELS;
    let x = Tensor::<3>::from_data(
        TensorData::new(xs.concat(), [xs.len(), CHANNELS, samples]),
        device,
    );
    let y = Tensor::<2>::from_data(
        TensorData::new(labels.concat(), [labels.len(), OUTPUTS]),
        device,
    );
    let diff = model.forward(x) - y;
    let loss = (diff.clone() * diff).mean();
    let value = loss.clone().into_scalar::<f32>();
    let grads = GradientsParams::from_grads(loss.backward(), model);
    let ids = model.param_ids();
    let values = |k: usize| -> Vec<f32> {
        let id = ParamId::from(ids[k]);
        let data = match k {
            0 | 2 => grads.get::<3>(id).map(Tensor::into_data),
            4 => grads.get::<2>(id).map(Tensor::into_data),
            _ => grads.get::<1>(id).map(Tensor::into_data),
        };
        data.unwrap().try_to_vec::<f32>().unwrap()
    };
    let mut out = Params::zeros(samples);
    for k in 0..6 {
        out.values[k] = values(k);
    }
    (value, out, grads)
}

fn native_gradient(params: &Params, xs: &[Vec<f32>], labels: &[[f32; OUTPUTS]]) -> (f32, Params) {
    let views: Vec<&[f32]> = xs.iter().map(Vec::as_slice).collect();
    let mut g = Params::zeros(params.samples());
    let loss = Backprop::new(params.samples()).loss_and_gradient(params, &views, labels, &mut g);
    (loss, g)
}

/// Largest difference of each tensor relative to that tensor's largest magnitude.
fn relative_differences(a: &Params, b: &Params) -> [f32; 6] {
    std::array::from_fn(|k| {
        let scale = b.values[k]
            .iter()
            .fold(f32::MIN_POSITIVE, |m, v| m.max(v.abs()));
        let worst = a.values[k]
            .iter()
            .zip(&b.values[k])
            .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
        worst / scale
    })
}

#[test]
fn the_gradient_equals_burns_autodiff() {
    let device = Device::flex().autodiff();
    // 61: one partial chunk of each block and odd remainders of both pools; 2,601:
    // three conv-1 chunks and six conv-2 chunks, the last ones partial.
    for samples in [61, 2_601] {
        let model = Cnn::seeded(samples, 11, &device);
        let (xs, labels) = batch(samples, 3);
        let (burn_loss, want, _) = burn_gradient(&model, &xs, &labels, &device);
        let params = Params::from_model(&model, samples).unwrap();
        let (loss, got) = native_gradient(&params, &xs, &labels);
        assert!(
            (loss - burn_loss).abs() <= 1e-5 * burn_loss,
            "samples {samples}: loss {loss} vs burn {burn_loss}"
        );
        // f32 sums of up to 3 × 2,598 products in another order (measured ≤ 1e-6):
        // 1e-5 of each tensor's largest element; a wrong route, shift or layout moves
        // whole entries (order 1 of the scale).
        let worst = relative_differences(&got, &want);
        for (k, w) in worst.iter().enumerate() {
            assert!(
                *w < 1e-5,
                "samples {samples}, {}: {w:e} of its scale",
                NAMES[k]
            );
        }
    }
}

#[test]
fn the_gradient_does_not_depend_on_the_thread_count() {
    let samples = 1_203;
    let params = Params::from_model(&Cnn::seeded(samples, 3, &Device::flex()), samples).unwrap();
    let (xs, labels) = batch(samples, 5);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| native_gradient(&params, &xs, &labels))
    };
    let one = run(1);
    assert_eq!(run(3), one);
    assert_eq!(run(2), one);
}

#[test]
fn adam_takes_burns_steps() {
    let device = Device::flex().autodiff();
    let samples = 61;
    let (xs, labels) = batch(samples, 4);
    let model = Cnn::seeded(samples, 5, &device);
    let mut params = Params::from_model(&model, samples).unwrap();
    let epsilon = 1e-8;
    let mut ours = Adam::new(epsilon, &params);
    let mut optim = AdamConfig::new().with_epsilon(epsilon).init();
    let mut model = model;
    for lr in [0.01, 0.005, 0.01] {
        let (_, g, grads) = burn_gradient(&model, &xs, &labels, &device);
        model = optim.step(lr, model, grads);
        ours.step(lr, &mut params, &g);
        let theirs = Params::from_model(&model, samples).unwrap();
        // The same f32 operations in the same order: equal to a few ulps of the
        // parameters (|p| ≤ 0.6 here, ulp 6e-8).
        for ((name, a), b) in NAMES.iter().zip(&params.values).zip(&theirs.values) {
            let worst = a
                .iter()
                .zip(b)
                .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                worst <= 2e-7,
                "{name} after step {}: {worst:e}",
                ours.time()
            );
        }
    }
}

#[test]
fn adam_state_survives_a_save_and_refuses_other_hyper_parameters() {
    let samples = 61;
    let mut params =
        Params::from_model(&Cnn::seeded(samples, 2, &Device::flex()), samples).unwrap();
    let (xs, labels) = batch(samples, 2);
    let mut adam = Adam::new(1e-8, &params);
    for _ in 0..2 {
        let (_, g) = native_gradient(&params, &xs, &labels);
        adam.step(0.01, &mut params, &g);
    }
    let dir = std::env::temp_dir().join(format!("moorfarm-adam-{}", std::process::id()));
    adam.save(&dir).unwrap();
    assert!(Adam::saved_in(&dir));
    let loaded = Adam::load(&dir, 1e-8, &params).unwrap();
    assert_eq!(loaded, adam);
    assert!(Adam::load(&dir, 1e-7, &params).is_err());
    assert!(Adam::load(&dir, 1e-8, &Params::zeros(401)).is_err());
    // A flipped byte in the moments is refused.
    let path = dir.join(adam::MOMENTS_FILE);
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[100] ^= 1;
    std::fs::write(&path, bytes).unwrap();
    assert!(Adam::load(&dir, 1e-8, &params).is_err());
    let _ = std::fs::remove_dir_all(dir);
}
