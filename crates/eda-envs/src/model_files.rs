//! Where the model XML files are: `EDA_MUJOCO_ASSETS` at run time, else the folder the build
//! was configured with (`.deps/mujoco/assets`, filled by `scripts/setup.sh`).

use std::path::PathBuf;

use crate::{EnvError, LocomotionTask};

/// The assets folder in use.
pub fn assets_dir() -> PathBuf {
    std::env::var_os("EDA_MUJOCO_ASSETS")
        .map(PathBuf::from)
        .or_else(|| option_env!("EDA_MUJOCO_ASSETS").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(".deps/mujoco/assets"))
}

/// The model file of `task`, which must exist.
pub fn model_path(task: LocomotionTask) -> Result<PathBuf, EnvError> {
    let path = assets_dir().join(task.model_file());
    if path.is_file() {
        Ok(path)
    } else {
        Err(EnvError::Model {
            path,
            why: "model file not found; run scripts/setup.sh (it copies Gymnasium's assets there) or set EDA_MUJOCO_ASSETS to a folder that holds it".into(),
        })
    }
}
