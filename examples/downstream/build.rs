//! libmujoco's folder (MUJOCO_DYNAMIC_LINK_DIR, set by the workspace's .cargo/config.toml) goes
//! into the run path of this crate's binary and tests, which simulate through eda-envs.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") else { return };
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.to_string_lossy());
}
