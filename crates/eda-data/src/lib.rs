#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod benchmark;
#[cfg(feature = "hdf5")]
mod d4rl_import;
mod epoch_sampler;
mod error;
mod f32_table;
mod grid_histogram;
#[cfg(feature = "hdf5")]
mod hdf5_read;
#[cfg(feature = "hdf5")]
mod minari_import;
mod nearest_energy;
mod preprocessing;
mod toy_reference;
mod toy_task;
mod transitions;

#[cfg(feature = "hdf5")]
pub use d4rl_import::import_d4rl;
#[cfg(feature = "hdf5")]
pub use minari_import::import_minari;
pub use epoch_sampler::{gather_rows, EpochSampler};
pub use f32_table::{read_f32_table, write_f32_table, F32Column};
pub use error::DataError;
pub use grid_histogram::{grid_bin, GridHistogram, GRID_BINS, GRID_HALF_WIDTH, HISTOGRAM_BINS};
pub use nearest_energy::NearestEnergy;
pub use preprocessing::{episode_returns, fraction_subset, locomotion_reward_scale, ObservationNormalizer};
pub use toy_reference::{Reweighting, ToyReference, EVALUATION_SIZE, REFERENCE_SIZE};
pub use toy_task::{eight_gaussians_center, ToySamples, ToyTask};
pub use transitions::{TransitionColumns, Transitions, TransitionsMeta, META_KEY};
