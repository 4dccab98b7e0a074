//! # zcoach-compile
//!
//! CompILE (compositional imitation learning and execution, Kipf et al. 2019) for Z-COACH's
//! skill discovery, with the paper's language term. Hand-written layers with analytic
//! gradients over `matrixmultiply`'s packed matrix kernels, every gradient checked against
//! finite differences in the tests; linked by the CLI only, never by a process binary.
//!
//! - [`gemm`], [`lstm`], [`layers`], [`distributions`], [`adam`]: the parts.
//! - [`model`]: the model (configuration, forward pass, loss and gradient, evaluation).
//! - [`train`]: training steps over all cores; [`denormals`]: subnormals flushed meanwhile.
//! - [`toy`]: the reference toy task and its training run.
//! - [`skills`]: expert laps as sequences, training to the plateau, the read-out of segments
//!   and skills, the model file.

pub mod adam;
pub mod denormals;
pub mod distributions;
pub mod gemm;
pub mod layers;
pub mod lstm;
pub mod model;
pub mod skills;
#[cfg(test)]
mod testing;
pub mod toy;
pub mod train;
