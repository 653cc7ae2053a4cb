//! Which burn backend trains and predicts: `flex` (the CPU backend, always built) or,
//! when the crate is built with the `cuda` or `wgpu` feature, a GPU.
//!
//! Chosen once per process by `MOORFARM_DEVICE` (`flex`, `cuda`, `cuda:N`, `wgpu`) or
//! by [`select`] (the `train --device` flag); the default is `flex`. Asking for a
//! backend this build lacks is a clear error, never a silent CPU fallback.

use std::sync::OnceLock;

use burn::tensor::Device;

/// Environment variable naming the backend.
pub const DEVICE_ENV: &str = "MOORFARM_DEVICE";

/// A backend choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// burn's `flex` CPU backend.
    Flex,
    /// CUDA device `index` (feature `cuda`).
    Cuda(usize),
    /// The default wgpu adapter (feature `wgpu`: Vulkan, Metal or DX12).
    Wgpu,
}

/// A backend that cannot be used.
#[derive(Debug, Clone, thiserror::Error)]
pub enum DeviceError {
    /// Not a backend name.
    #[error("unknown device {0:?}: expected flex, cuda, cuda:N or wgpu")]
    Unknown(String),
    /// Named, but not compiled in.
    #[error("device {0} needs moorfarm built with `--features {1}` (this build has flex only)")]
    NotBuilt(&'static str, &'static str),
    /// A second, different choice after the first use.
    #[error("the device was already chosen as {0:?}")]
    AlreadyChosen(Backend),
}

impl std::str::FromStr for Backend {
    type Err = DeviceError;

    fn from_str(s: &str) -> Result<Self, DeviceError> {
        match s.trim() {
            "" | "flex" | "cpu" => Ok(Self::Flex),
            "cuda" => Ok(Self::Cuda(0)),
            "wgpu" => Ok(Self::Wgpu),
            other => other
                .strip_prefix("cuda:")
                .and_then(|n| n.parse().ok())
                .map(Self::Cuda)
                .ok_or_else(|| DeviceError::Unknown(other.to_owned())),
        }
    }
}

impl Backend {
    /// Whether this build can run it.
    ///
    /// # Errors
    /// The backend's feature is not compiled in.
    pub fn check(self) -> Result<Self, DeviceError> {
        match self {
            Self::Flex => Ok(self),
            Self::Cuda(_) if cfg!(feature = "cuda") => Ok(self),
            Self::Cuda(_) => Err(DeviceError::NotBuilt("cuda", "cuda")),
            Self::Wgpu if cfg!(feature = "wgpu") => Ok(self),
            Self::Wgpu => Err(DeviceError::NotBuilt("wgpu", "wgpu")),
        }
    }

    /// The inference device of this backend.
    fn device(self) -> Device {
        match self {
            #[cfg(feature = "cuda")]
            Self::Cuda(i) => Device::cuda(i),
            #[cfg(feature = "wgpu")]
            Self::Wgpu => Device::wgpu(burn::tensor::DeviceKind::DefaultDevice),
            _ => Device::flex(),
        }
    }
}

static CHOSEN: OnceLock<Backend> = OnceLock::new();

/// Fixes the backend of this process (before the first training or prediction).
///
/// # Errors
/// A backend this build lacks, or a different one already in use.
pub fn select(backend: Backend) -> Result<(), DeviceError> {
    let backend = backend.check()?;
    let chosen = *CHOSEN.get_or_init(|| backend);
    if chosen == backend {
        Ok(())
    } else {
        Err(DeviceError::AlreadyChosen(chosen))
    }
}

/// The process's backend: [`select`]ed, else `MOORFARM_DEVICE`, else flex.
///
/// # Errors
/// `MOORFARM_DEVICE` names an unknown backend or one this build lacks.
pub fn backend() -> Result<Backend, DeviceError> {
    if let Some(b) = CHOSEN.get() {
        return Ok(*b);
    }
    let wanted: Backend = std::env::var(DEVICE_ENV).unwrap_or_default().parse()?;
    let wanted = wanted.check()?;
    Ok(*CHOSEN.get_or_init(|| wanted))
}

/// The device for inference (validation, prediction).
///
/// # Errors
/// As [`backend`].
pub fn inference() -> Result<Device, DeviceError> {
    Ok(backend()?.device())
}

/// The device for training (autodiff on the inference device).
///
/// # Errors
/// As [`backend`].
pub fn training() -> Result<Device, DeviceError> {
    Ok(inference()?.autodiff())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_missing_backends_are_refused_plainly() {
        assert_eq!("flex".parse::<Backend>().unwrap(), Backend::Flex);
        assert_eq!("cuda:1".parse::<Backend>().unwrap(), Backend::Cuda(1));
        assert!(matches!(
            "tpu".parse::<Backend>(),
            Err(DeviceError::Unknown(_))
        ));
        assert!(Backend::Flex.check().is_ok());
        if !cfg!(feature = "cuda") {
            let e = Backend::Cuda(0).check().unwrap_err().to_string();
            assert!(e.contains("--features cuda"), "{e}");
        }
    }
}
