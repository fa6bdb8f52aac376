//! With the `mujoco` feature: libmujoco's folder (MUJOCO_DYNAMIC_LINK_DIR, set by the
//! workspace's .cargo/config.toml) goes into the run path of the `eda` binary and its tests.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some() {
        if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
            println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
        }
    }
}
