//! The setups `coordinator run --preset` knows: the paper's full study, the same with a
//! CPU-practical training schedule, and a scaled-down pipeline that finishes in minutes.

use proto::SimSettings;
use proto::api::{CampaignSpec, DesignSpec};
use sim::model::{ModelFile, ModelSpec};
use train::fit::TrainConfig;

use coordinator::training::{DEFAULT_VALIDATION_FRACTION, TrainingRequest};

/// Folds of the paper's cross-validation (Table 3).
pub const PAPER_FOLDS: usize = 5;
/// Quick preset: levels per line of the grid (4³ = 64 cases).
pub const QUICK_GRID_LEVELS: u32 = 4;
/// Quick preset: Latin-hypercube test cases.
pub const QUICK_LHS_CASES: u32 = 16;
/// Quick preset: simulated record [s] (1,201 samples at 0.05 s).
pub const QUICK_DURATION_S: f64 = 60.0;
/// Smoke preset: simulated record [s].
pub const SMOKE_DURATION_S: f64 = 20.0;
/// Quick preset: upper bound on epochs (early stopping usually ends sooner).
pub const QUICK_EPOCHS: usize = 100;

/// A named setup.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The pipeline scaled down to minutes on two cores: 4³ grid + 16 LHS cases of
    /// 60 s, at most 100 epochs with early stopping, 5-fold CV. Not the paper's numbers.
    Quick,
    /// The paper's setup: 10³ grid + 100 LHS cases of 900 s at 0.05 s, the Table-2
    /// CNN, Adam lr 0.01, batch 32, 600 epochs, 5-fold CV (days on a CPU; for a GPU).
    Paper,
    /// The paper's data and network with a CPU-practical schedule: Adam from
    /// learning rate 1e-3 (the paper's 0.01 kills the ReLUs here, see
    /// `TrainConfig::cpu_practical`), halved on 10-epoch plateaus, early stopping after
    /// 30 (600 epochs at most).
    PaperCpu,
    /// Seconds, for the end-to-end tests: 3³ grid + 4 LHS cases of 20 s, 3 epochs,
    /// 2-fold CV.
    #[value(hide = true)]
    Smoke,
}

impl Preset {
    /// Its name on the command line and in the campaign.
    pub fn name(self) -> &'static str {
        match self {
            Self::Quick => "quick",
            Self::Paper => "paper",
            Self::PaperCpu => "paper-cpu",
            Self::Smoke => "smoke",
        }
    }

    /// The campaign it creates.
    pub fn campaign(self) -> CampaignSpec {
        match self {
            Self::Quick => CampaignSpec {
                name: "quick preset (scaled down: not the paper's numbers)".into(),
                settings: SimSettings {
                    duration_s: QUICK_DURATION_S,
                    ..SimSettings::default()
                },
                design: DesignSpec {
                    grid_levels: QUICK_GRID_LEVELS,
                    lhs_cases: QUICK_LHS_CASES,
                    ..DesignSpec::default()
                },
                ..CampaignSpec::default()
            },
            Self::Smoke => CampaignSpec {
                name: "smoke test (not the paper's numbers)".into(),
                model: Some(ModelSpec::oc4_coarse()),
                settings: SimSettings {
                    duration_s: SMOKE_DURATION_S,
                    ..SimSettings::default()
                },
                design: DesignSpec {
                    grid_levels: 3,
                    lhs_cases: 4,
                    ..DesignSpec::default()
                },
                ..CampaignSpec::default()
            },
            // Both paper presets share one dataset.
            Self::Paper | Self::PaperCpu => CampaignSpec {
                name: "paper preset (1,000 grid + 100 LHS cases, 900 s)".into(),
                ..CampaignSpec::default()
            },
        }
    }

    /// The training run it starts once the dataset is complete.
    pub fn training(self) -> TrainingRequest {
        let config = match self {
            Self::Quick => TrainConfig {
                learning_rate: 1e-3,
                batch_size: 8,
                epochs: QUICK_EPOCHS,
                early_stopping_patience: 20,
                plateau_patience: 8,
                ..TrainConfig::default()
            },
            Self::Paper => TrainConfig::default(),
            Self::PaperCpu => TrainConfig::cpu_practical(),
            Self::Smoke => TrainConfig {
                learning_rate: 1e-3,
                batch_size: 8,
                epochs: 3,
                ..TrainConfig::default()
            },
        };
        let folds = if self == Self::Smoke { 2 } else { PAPER_FOLDS };
        TrainingRequest {
            config,
            validation_fraction: DEFAULT_VALIDATION_FRACTION,
            allow_incomplete: false,
            cross_validation_folds: folds,
            concurrent_folds: None,
            cross_validation_epochs: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_the_papers_setup() {
        let c = Preset::Paper.campaign();
        c.validate().unwrap();
        assert_eq!(c.design.cases().len(), 1_100);
        assert_eq!(c.settings.sample_count(), 18_001);
        let t = Preset::Paper.training();
        assert_eq!(
            (t.config.epochs, t.config.batch_size, t.config.learning_rate),
            (600, 32, 0.01)
        );
        assert_eq!(t.cross_validation_folds, 5);
        assert_eq!(
            t.config.early_stopping_patience, 0,
            "the paper trains all epochs"
        );
        // 200 of the 1,000 grid cases validate, as the paper's 800/200 split.
        assert!((t.validation_fraction * 1000.0 - 200.0).abs() < 1e-9);
    }

    #[test]
    fn the_quick_preset_is_small_and_says_so() {
        let c = Preset::Quick.campaign();
        c.validate().unwrap();
        assert_eq!(c.design.cases().len(), 80);
        assert!(c.name.contains("not the paper"));
        Preset::Quick.training().config.validate().unwrap();
        assert_eq!(Preset::PaperCpu.campaign(), Preset::Paper.campaign());
    }
}
