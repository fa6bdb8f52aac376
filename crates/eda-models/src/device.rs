//! Picking the compute device from a name given at run time (`--device flex`).

use burn::tensor::Device;

use crate::ModelError;

/// The device names this build understands.
pub fn device_names() -> Vec<&'static str> {
    let mut names = vec!["flex"];
    if cfg!(feature = "ndarray") {
        names.push("ndarray");
    }
    if cfg!(feature = "vulkan") {
        names.push("vulkan");
    }
    names
}

/// The device called `name`: `flex` (the CPU default), `ndarray` (with that feature) or
/// `vulkan` (with that feature: burn's wgpu backend pinned to Vulkan).
pub fn device_from_name(name: &str) -> Result<Device, ModelError> {
    match name {
        "flex" => Ok(Device::flex()),
        #[cfg(feature = "ndarray")]
        "ndarray" => Ok(Device::ndarray()),
        "ndarray" => Err(unavailable(name, "ndarray")),
        // The first GPU the Vulkan loader offers (wgpu's adapter choice).
        #[cfg(feature = "vulkan")]
        "vulkan" => Ok(Device::vulkan(burn::tensor::DeviceKind::DefaultDevice)),
        "wgpu" | "vulkan" | "cuda" => Err(unavailable(name, name)),
        _ => Err(ModelError::Device { name: name.into(), why: format!("unknown; this build knows {}", device_names().join(", ")) }),
    }
}

fn unavailable(name: &str, feature: &str) -> ModelError {
    ModelError::Device { name: name.into(), why: format!("this build has no `{feature}` backend (cargo feature `{feature}` of eda-models)") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_or_explain() {
        assert!(device_from_name("flex").is_ok());
        let e = device_from_name("tpu").unwrap_err().to_string();
        assert!(e.contains("tpu") && e.contains("flex"), "{e}");
        if !cfg!(feature = "ndarray") {
            assert!(device_from_name("ndarray").unwrap_err().to_string().contains("cargo feature"));
        }
    }
}
