//! The model file `zcoach segments train` writes (`zcoach-compile-model/1`, JSON): the
//! configuration, the training settings, the features' normalisation and every parameter
//! tensor, so that the skills can be read out again from new laps.

use serde::{Deserialize, Serialize};
use zcoach_core::track::TrackId;

use super::dataset::{ACTIONS, Normalisation, STATE};
use super::discover::Settings;
use crate::model::{CompIle, Config};

pub const MODEL_FORMAT: &str = "zcoach-compile-model/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub format: String,
    pub track: TrackId,
    pub rate_hz: f64,
    pub state: Vec<String>,
    pub actions: Vec<String>,
    pub normalisation: Normalisation,
    /// The feedback clusters' descriptions, with the language term.
    pub clusters: Option<Vec<String>>,
    pub settings: Settings,
    pub config: Config,
    pub tensors: Vec<Vec<f32>>,
}

impl ModelFile {
    pub fn new(
        model: &CompIle<f32>,
        track: TrackId,
        rate_hz: f64,
        normalisation: Normalisation,
        clusters: Option<Vec<String>>,
        settings: Settings,
    ) -> Self {
        ModelFile {
            format: MODEL_FORMAT.into(),
            track,
            rate_hz,
            state: STATE.iter().map(|s| s.to_string()).collect(),
            actions: ACTIONS.iter().map(|s| s.to_string()).collect(),
            normalisation,
            clusters,
            settings,
            config: model.config,
            tensors: model.tensors().iter().map(|t| t.to_vec()).collect(),
        }
    }

    /// The model, its tensors checked against the configuration's shapes.
    pub fn model(&self) -> Result<CompIle<f32>, String> {
        if self.format != MODEL_FORMAT {
            return Err(format!(
                "format is \"{}\", expected \"{MODEL_FORMAT}\"",
                self.format
            ));
        }
        let mut m = CompIle::<f32>::new(self.config, 0);
        let mut slots = m.tensors_mut();
        if slots.len() != self.tensors.len() {
            return Err(format!(
                "{} tensors for a model of {}",
                self.tensors.len(),
                slots.len()
            ));
        }
        for (k, (slot, t)) in slots.iter_mut().zip(&self.tensors).enumerate() {
            if slot.len() != t.len() || t.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "tensor {k}: {} values (expected {}), or not finite",
                    t.len(),
                    slot.len()
                ));
            }
            slot.copy_from_slice(t);
        }
        drop(slots);
        Ok(m)
    }
}
