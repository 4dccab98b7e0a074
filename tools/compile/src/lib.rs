//! # zcoach-compile
//!
//! CompILE (compositional imitation learning and execution) for Z-COACH's skill discovery,
//! issue 5. Built on hand-written layers with analytic gradients over `matrixmultiply`'s
//! packed matrix kernels, every gradient checked against finite differences in the tests.
//! So far: the matrix products ([`gemm`]), the LSTM layer of the encoder with CompILE's state
//! mask ([`lstm`]), the embedding, dense layers, ReLU and weighted softmax cross-entropy
//! ([`layers`]), Gumbel-softmax and Gaussian samples, the KL terms, the Poisson length prior
//! and the log cumulative sum of the masks ([`distributions`]), the Adam optimiser ([`adam`])
//! and the reference toy task's data ([`toy`]); the
//! boundary and latent heads, the decoder, the loss and training follow.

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
