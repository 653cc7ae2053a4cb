//! moorfarm's failure identifier: the paper's 1-D CNN (section 3.2, Table 2) in burn.
//!
//! Inputs are the 9-channel traces of the farm, standardised per channel with
//! statistics of the training split only; outputs are the three stiffness reductions
//! in percent (as the paper's MSE and MAE are). Adam with PyTorch's ε = 1e-8, lr 0.01,
//! batch 32, 600 epochs by default.
//!
//! # Layout
//! - [`alloc`]: glibc malloc settings that keep the step's big tensors mapped.
//! - [`model`]: the network and its shapes.
//! - [`metrics`]: MSE, MAE, R² per line and overall (paper eqs. 11a–c).
//! - [`data`]: the dataset, per-channel standardisation, splits and k-fold partitions.
//! - [`fit`]: the training loop (Adam, best-on-validation, checkpoints) and prediction.
//! - [`trained`]: a trained network with its standardisation and history.
//! - [`infer`]: the inference forward pass in this crate's own cache-blocked kernels.
//! - [`native`]: the CPU training step in this crate's own kernels (back-propagation
//!   and a fused Adam).
//! - [`artifacts`]: config, weights, normalisation, history and metrics on disk.
//! - [`physics`]: the physics-guided identifier (per-line signatures, a Gaussian
//!   process per line, calibrated intervals, verdict, out-of-distribution signal).
//! - [`cv`]: k-fold cross-validation and the Table-3 layout.
//! - [`dataset_dir`]: a dataset folder (cases.json + binary traces).
//! - [`run`]: a whole run (split, train, test on LHS, artifacts), shared by the CLI
//!   and the coordinator.
//! - [`cli`]: the `train` command line.

pub mod alloc;
pub mod artifacts;
pub mod cli;
pub mod cv;
pub mod data;
pub mod dataset_dir;
pub mod device;
pub mod fit;
pub mod infer;
pub mod metrics;
pub mod model;
pub mod native;
pub mod physics;
pub mod run;
pub mod trained;
