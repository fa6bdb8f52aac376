//! A missing model file names the path it looked for and how to get it (own process: it sets
//! EDA_MUJOCO_ASSETS).
#![cfg(feature = "mujoco")]

use eda_envs::{LocomotionEnv, LocomotionTask};

#[test]
fn a_missing_model_file_says_where_it_looked_and_what_to_run() {
    let empty = std::env::temp_dir().join(format!("eda-envs-no-assets-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    // SAFETY: the only test in this process.
    unsafe { std::env::set_var("EDA_MUJOCO_ASSETS", &empty) };
    let e = LocomotionEnv::new(LocomotionTask::Hopper).err().expect("no model file there").to_string();
    assert!(e.contains(&empty.join("hopper.xml").display().to_string()) && e.contains("scripts/setup.sh"), "{e}");
}
