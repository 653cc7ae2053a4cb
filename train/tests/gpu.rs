//! The wgpu backend against `flex`: the same seeded network gives the same forward
//! pass (the inference path and the autodiff path, which pool differently), and
//! `fit` trains on the device as `train --device wgpu` does.
//!
//! Built only with `--features wgpu`, and needs a Vulkan, Metal or DX12 adapter. With
//! no GPU, Mesa's CPU Vulkan driver is one (Debian: `apt-get install
//! mesa-vulkan-drivers`): `cargo test --release -p moorfarm-train --features wgpu
//! --test gpu`. CI does not build it (the wgpu stack doubles the build).
#![cfg(feature = "wgpu")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use burn::tensor::{Device, DeviceKind, Tensor, TensorData};
use train::data::{Dataset, Example};
use train::fit::{Checkpoints, TrainConfig, fit};
use train::model::Cnn;

/// Samples per channel of the test inputs (short: the software adapter is slow).
const SAMPLES: usize = 201;
/// Batch of the forward comparison.
const BATCH: usize = 4;
/// Agreement of the two backends, relative to the largest output: f32 sums in other
/// orders (and fused multiply-adds) differ by a few ulp per term; the head sums
/// 128 × 48 products, so 1e-4 is ≈ 100× the expected rounding and far below any
/// wrong index or missing term.
const RELATIVE_TOLERANCE: f32 = 1e-4;

fn inputs() -> Vec<f32> {
    // Deterministic, smooth and signed, like standardised traces.
    (0..BATCH * 9 * SAMPLES)
        .map(|k| ((k as f32) * 0.37).sin() + 0.3 * ((k as f32) * 0.011).cos())
        .collect()
}

fn forward(device: &Device, seed: u64) -> Vec<f32> {
    let model = Cnn::seeded(SAMPLES, seed, device);
    let x = Tensor::<3>::from_data(TensorData::new(inputs(), [BATCH, 9, SAMPLES]), device);
    model.forward(x).into_data().try_to_vec::<f32>().unwrap()
}

fn assert_close(reference: &[f32], got: &[f32], what: &str) {
    assert_eq!(reference.len(), got.len());
    let scale = reference.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let worst = reference
        .iter()
        .zip(got)
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        worst <= RELATIVE_TOLERANCE * scale,
        "{what}: largest difference {worst:e} of outputs up to {scale:e}"
    );
}

#[test]
fn the_seeded_network_gives_flex_s_forward_pass_on_wgpu() {
    let wgpu = Device::wgpu(DeviceKind::DefaultDevice);
    let reference = forward(&Device::flex(), 7);
    assert_close(&reference, &forward(&wgpu, 7), "inference");
    assert_close(
        &forward(&Device::flex().autodiff(), 7),
        &forward(&wgpu.clone().autodiff(), 7),
        "autodiff",
    );
    // And the comparison can fail: another seed is another network.
    let other = forward(&wgpu, 8);
    let scale = reference.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(
        reference
            .iter()
            .zip(&other)
            .any(|(a, b)| (a - b).abs() > 1e-2 * scale)
    );
}

#[test]
fn fit_trains_on_wgpu() {
    train::device::select("wgpu".parse().unwrap()).unwrap();
    let mut k = 0u32;
    let data = Dataset {
        samples: 40,
        dt_s: 0.05,
        examples: (0..4)
            .map(|i| Example {
                input: (0..9 * 40)
                    .map(|_| {
                        k += 1;
                        ((k as f32) * 0.618).fract()
                    })
                    .collect(),
                label: [10.0 * i as f32, 80.0 - 15.0 * i as f32, 45.0],
            })
            .collect(),
    };
    let all = [0, 1, 2, 3];
    let config = TrainConfig {
        learning_rate: 3e-3,
        batch_size: 4,
        epochs: 200,
        ..TrainConfig::default()
    };
    let trained = fit(&data, &all, &all, &config, Checkpoints::None, |_| true).unwrap();
    let first = trained.history[0].train_loss;
    let best = trained.history[trained.best_epoch - 1].validation_loss;
    assert!(first > 500.0, "initial loss {first}");
    assert!(best < 1e-2 * first, "loss {first} → {best}");
}
