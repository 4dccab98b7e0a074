//! The whole model's gradient against central finite differences (every parameter of a tiny
//! model, both modes, language term on, the length prior on the first boundary in one and on
//! every boundary in the other), with the training noise held fixed.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::testing::{assert_gradient, signed};

fn tiny_tokens() -> (Config, Batch<f64>) {
    let config = Config {
        encoding: Encoding::Tokens { vocabulary: 4 },
        reconstruction: Reconstruction::Tokens { classes: 4 },
        language: Some(Language {
            clusters: 3,
            weight: 0.7,
        }),
        hidden: 3,
        latent: 2,
        latent_dist: Latent::Gaussian,
        segments: 3,
        temp_b: 0.8,
        beta_b: 0.3,
        beta_z: 0.2,
        prior_rate: 2.0,
        length_prior: LengthPrior::First,
        mask_padding: false,
    };
    let symbols = vec![
        1, 1, 2, 3, 3, 0, //
        2, 3, 3, 1, 0, 0, //
        3, 1, 2, 2, 2, 0,
    ];
    let batch = Batch {
        rows: 3,
        steps: 6,
        lengths: vec![6, 5, 6],
        inputs: Inputs::Tokens(symbols.clone()),
        targets: Targets::Tokens(symbols),
        labels: Some(vec![
            0, 0, 1, 2, 2, 2, //
            1, 2, 2, 0, 0, 0, //
            2, 0, 1, 1, 1, 1,
        ]),
    };
    (config, batch)
}

fn tiny_trajectories() -> (Config, Batch<f64>) {
    let config = Config {
        encoding: Encoding::Features { width: 3 },
        reconstruction: Reconstruction::Continuous {
            actions: 2,
            states: 1,
            beta_s: 0.5,
        },
        language: Some(Language {
            clusters: 2,
            weight: 1.3,
        }),
        hidden: 3,
        latent: 3,
        latent_dist: Latent::Concrete { temp: 0.7 },
        segments: 3,
        temp_b: 1.0,
        beta_b: 0.1,
        beta_z: 0.1,
        prior_rate: 3.0,
        length_prior: LengthPrior::Every,
        mask_padding: true,
    };
    let (rows, steps) = (2, 7);
    let mut rnd = signed(17);
    let features: Vec<f64> = (0..rows * steps * 3).map(|_| rnd()).collect();
    let actions: Vec<f64> = (0..rows * steps * 2).map(|_| rnd()).collect();
    let states: Vec<f64> = (0..rows * steps).map(|_| rnd()).collect();
    let batch = Batch {
        rows,
        steps,
        lengths: vec![7, 5],
        inputs: Inputs::Features(features),
        targets: Targets::Continuous { actions, states },
        labels: Some((0..rows * steps).map(|k| (k / 3 % 2) as u32).collect()),
    };
    (config, batch)
}

fn check_all_gradients(config: Config, batch: Batch<f64>, seed: u64) {
    batch.check(&config).unwrap();
    let model = CompIle::<f64>::new(config, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Noise::draw(&config, batch.rows, batch.steps, &mut rng);
    let pass = model.forward(&batch, Mode::Train(&noise));
    let (losses, grads) = model.gradients(&batch, &pass);
    // (The concrete KL leaves out its constant ln K, so it is negative.)
    assert!(losses.kl_b > 0.0 && losses.kl_z != 0.0 && losses.language > 0.0);
    assert!((losses.total - model.losses(&batch, &pass).total).abs() < 1e-12);
    let tensors = model.tensors();
    let analytic = grads.tensors();
    assert_eq!(tensors.len(), analytic.len());
    for (k, (v, g)) in tensors.iter().zip(&analytic).enumerate() {
        assert!(g.iter().any(|x| *x != 0.0), "tensor {k} has a gradient");
        assert_gradient(&format!("tensor {k}"), v, g, 1e-5, |w| {
            let mut m = model.clone();
            m.tensors_mut()[k].copy_from_slice(w);
            m.losses(&batch, &m.forward(&batch, Mode::Train(&noise)))
                .total
        });
    }
}

#[test]
fn the_token_models_gradient_agrees_with_finite_differences() {
    let (config, batch) = tiny_tokens();
    check_all_gradients(config, batch, 5);
}

#[test]
fn the_trajectory_models_gradient_agrees_with_finite_differences() {
    let (config, batch) = tiny_trajectories();
    check_all_gradients(config, batch, 9);
}

#[test]
fn evaluation_places_hard_boundaries_in_order_and_ends_at_the_marker() {
    let (config, batch) = tiny_tokens();
    let model = CompIle::<f64>::new(config, 2);
    let pass = model.forward(&batch, Mode::Eval);
    for sp in &pass.segments {
        assert!(sp.b.iter().all(|v| *v == 0.0 || *v == 1.0));
    }
    for (r, ends) in model.boundaries(&pass).iter().enumerate() {
        assert_eq!(ends.len(), 3);
        assert!(ends.windows(2).all(|w| w[0] <= w[1]), "{ends:?}");
        assert_eq!(*ends.last().unwrap(), batch.lengths[r] - 1);
    }
    let acc = model.reconstruction_accuracy(&batch, &pass);
    assert!((0.0..=1.0).contains(&acc));
}

#[test]
fn a_batch_that_does_not_fit_the_model_is_refused_with_its_reason() {
    let (config, mut batch) = tiny_tokens();
    batch.lengths[1] = 9;
    assert!(batch.check(&config).unwrap_err().contains("sequence 1"));
    let (config, mut batch) = tiny_trajectories();
    if let Inputs::Features(f) = &mut batch.inputs {
        f[3 * 7 + 4] = f64::NAN; // row 1, step 0, feature 1
    }
    let e = batch.check(&config).unwrap_err();
    assert!(e.contains("not finite") && e.contains("sequence 1"), "{e}");
    let (config, mut batch) = tiny_tokens();
    batch.labels = None;
    assert!(batch.check(&config).unwrap_err().contains("labels"));
}
