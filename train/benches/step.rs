//! One training step of the Table-2 network at the paper's size: batch 32 of
//! 9 × 18,001 inputs, forward + backward + Adam, through burn's autodiff (flex) and
//! through `train::native` (this crate's kernels: what a CPU training runs), and the
//! inference forward pass alone through burn and `train::infer`; with `epoch`, one
//! whole epoch of 800 cases (25 steps) each way.
//!
//! `cargo bench -p moorfarm-train --bench step [-- STEPS] [epoch] [thread]`
//! (`thread`: everything on a spawned thread, as a training in the coordinator or in
//! parallel cross-validation folds runs, instead of the main thread)
//! (`--no-default-features` leaves out the AVX-512 kernels). On a GPU build
//! (`--features wgpu` or `cuda`), `MOORFARM_DEVICE=wgpu` or `cuda` times burn on the GPU.

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Distribution, Tensor};
use train::model::Cnn;

type BenchResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

fn main() -> BenchResult {
    // As the `coordinator` and `train` binaries do; `MOORFARM_BENCH_ARENAS=1` leaves
    // glibc's arena per thread (what a spawned thread's training then costs).
    if std::env::var_os("MOORFARM_BENCH_ARENAS").is_none() {
        train::alloc::one_arena();
    }
    if std::env::args().any(|a| a == "thread") {
        return std::thread::spawn(bench)
            .join()
            .map_err(|_| "the bench thread panicked")?;
    }
    bench()
}

fn bench() -> BenchResult {
    let steps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let epoch = std::env::args().any(|a| a == "epoch");
    // As every training does (see `train::alloc`); `MOORFARM_BENCH_GLIBC_MMAP=1` skips
    // it to measure glibc's default behaviour.
    let _heap = std::env::var_os("MOORFARM_BENCH_GLIBC_MMAP")
        .is_none()
        .then(train::alloc::TrainingHeap::enter);
    // `MOORFARM_DEVICE=wgpu|cuda` (with the crate built `--features wgpu|cuda`) times
    // a GPU instead.
    let backend = train::device::backend()?;
    let device = train::device::training()?;
    device.seed(1);
    let mut model = Cnn::new(18_001, &device);
    let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
    let x = Tensor::<3>::random([32, 9, 18_001], Distribution::Normal(0.0, 1.0), &device);
    let y = Tensor::<2>::random([32, 3], Distribution::Uniform(0.0, 90.0), &device);
    let mut times = Vec::new();
    for _ in 0..=steps {
        let t = Instant::now();
        let diff = model.forward(x.clone()) - y.clone();
        let loss = (diff.clone() * diff).mean();
        let _ = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(0.01, model, grads);
        times.push(t.elapsed().as_secs_f64());
    }
    // The first step includes allocation warm-up.
    let rest = &times[1..];
    let mean = rest.iter().sum::<f64>() / rest.len() as f64;
    println!(
        "training step, batch 32 × 9 × 18,001, {backend:?} ({} CPU threads): {mean:.2} s mean of {} (first {:.2} s)",
        std::thread::available_parallelism().map_or(1, usize::from),
        rest.len(),
        times[0]
    );
    println!(
        "⇒ burn autodiff: one paper epoch (800 cases, 25 steps) ≈ {:.0} s; 600 epochs ≈ {:.1} h",
        25.0 * mean,
        600.0 * 25.0 * mean / 3600.0
    );
    // The forward pass alone, in inference mode (what PyTorch's 1.1 s compares with).
    let eval = model.valid();
    let inference = train::device::inference()?;
    let xi = Tensor::<3>::random([32, 9, 18_001], Distribution::Normal(0.0, 1.0), &inference);
    let mut fwd = Vec::new();
    for _ in 0..=steps {
        let t = Instant::now();
        let _ = eval.forward(xi.clone()).into_data();
        fwd.push(t.elapsed().as_secs_f64());
    }
    let f = fwd[1..].iter().sum::<f64>() / (fwd.len() - 1) as f64;
    println!(
        "forward pass, batch 32, inference: {f:.2} s mean of {steps} (first {:.2} s)",
        fwd[0]
    );
    // The same pass in this crate's cache-blocked kernels (`train::infer`), on the
    // same records.
    let cpu = train::infer::CpuCnn::new(&eval, 18_001)?;
    let records: Vec<f32> = xi.into_data().try_to_vec().map_err(|e| format!("{e:?}"))?;
    let views: Vec<&[f32]> = records.chunks_exact(9 * 18_001).collect();
    let mut own = Vec::new();
    for _ in 0..=steps {
        let t = Instant::now();
        let _ = cpu.forward(&views);
        own.push(t.elapsed().as_secs_f64());
    }
    let o = own[1..].iter().sum::<f64>() / (own.len() - 1) as f64;
    println!(
        "forward pass, batch 32, train::infer: {o:.3} s mean of {steps} (first {:.3} s, min {:.3} s)",
        own[0],
        own[1..].iter().copied().fold(f64::INFINITY, f64::min)
    );
    // The CPU training step in this crate's own kernels (`train::native`: hand-written
    // back-propagation and a fused Adam), the path every CPU training takes, on the
    // same batch and starting weights as burn's step above.
    let initial = Cnn::new(18_001, &inference);
    let mut params = train::native::Params::from_model(&initial, 18_001)?;
    let mut adam = train::native::Adam::new(1e-8, &params);
    let mut backprop = train::native::Backprop::new(18_001);
    let mut gradient = train::native::Params::zeros(18_001);
    let batch: Vec<f32> = x
        .clone()
        .into_data()
        .try_to_vec()
        .map_err(|e| format!("{e:?}"))?;
    let batch_views: Vec<&[f32]> = batch.chunks_exact(9 * 18_001).collect();
    let labels: Vec<[f32; 3]> = y
        .clone()
        .into_data()
        .try_to_vec::<f32>()
        .map_err(|e| format!("{e:?}"))?
        .chunks_exact(3)
        .map(|l| [l[0], l[1], l[2]])
        .collect();
    let mut native = Vec::new();
    for _ in 0..=steps {
        let t = Instant::now();
        let _ = backprop.loss_and_gradient(&params, &batch_views, &labels, &mut gradient);
        adam.step(0.01, &mut params, &gradient);
        native.push(t.elapsed().as_secs_f64());
    }
    let n = native[1..].iter().sum::<f64>() / (native.len() - 1) as f64;
    println!(
        "training step, batch 32, train::native (the CPU training path): {n:.3} s mean of {steps} (first {:.3} s, min {:.3} s)",
        native[0],
        native[1..].iter().copied().fold(f64::INFINITY, f64::min)
    );
    println!(
        "⇒ train::native: one paper epoch (800 cases, 25 steps) ≈ {:.0} s; 600 epochs ≈ {:.1} h",
        25.0 * n,
        600.0 * 25.0 * n / 3600.0
    );
    if epoch {
        let t = Instant::now();
        for _ in 0..25 {
            let diff = model.forward(x.clone()) - y.clone();
            let loss = (diff.clone() * diff).mean();
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(0.01, model, grads);
        }
        println!(
            "one epoch, 800 cases (25 steps of 32), burn autodiff: {:.1} s",
            t.elapsed().as_secs_f64()
        );
        let t = Instant::now();
        for _ in 0..25 {
            let _ = backprop.loss_and_gradient(&params, &batch_views, &labels, &mut gradient);
            adam.step(0.01, &mut params, &gradient);
        }
        println!(
            "one epoch, 800 cases (25 steps of 32), train::native: {:.1} s",
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
