//! What an alignment run carries from step to step and saves when it checkpoints: the policy
//! being trained and, with `ema`, the moving average of its weights (R2).

use burn::module::Module;
use burn::tensor::Device;
use eda_models::checkpoint::Checkpointable;
use eda_models::{Bdm, BdmConfig, ModelError};
use serde::{Deserialize, Serialize};

/// The shapes of an [`AlignmentProgress`]: the BDM's, and whether it holds an average.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AlignmentProgressConfig {
    bdm: BdmConfig,
    average: bool,
}

/// The policy (trained by Adam) and its weights' moving average (no gradient).
#[derive(Module, Debug)]
pub(crate) struct AlignmentProgress {
    pub(crate) policy: Bdm,
    pub(crate) average: Option<Bdm>,
    #[module(skip)]
    config: AlignmentProgressConfig,
}

impl AlignmentProgress {
    /// The start of a run from `behavior`: the policy is a copy of it, and so is the average
    /// when `average` is asked for.
    pub(crate) fn new(behavior: Bdm, average: bool) -> Self {
        let config = AlignmentProgressConfig { bdm: behavior.config().clone(), average };
        let average = average.then(|| behavior.clone().no_grad());
        Self { policy: behavior, average, config }
    }

    /// The aligned policy: the average when there is one, else the last iterate.
    pub(crate) fn into_aligned(self) -> Bdm {
        self.average.unwrap_or(self.policy)
    }
}

impl Checkpointable for AlignmentProgress {
    const KIND: &'static str = "alignment_progress";
    type Config = AlignmentProgressConfig;
    fn checkpoint_config(&self) -> &AlignmentProgressConfig {
        &self.config
    }
    fn from_checkpoint_config(config: AlignmentProgressConfig, device: &Device) -> Result<Self, ModelError> {
        let policy = Bdm::new(config.bdm.clone(), 0, device)?;
        let average = config.average.then(|| Bdm::new(config.bdm.clone(), 0, device).map(Module::no_grad)).transpose()?;
        Ok(Self { policy, average, config })
    }
}
