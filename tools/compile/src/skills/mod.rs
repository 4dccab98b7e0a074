//! Skill discovery on expert laps (the paper's stage (i)): the laps as state+action sequences
//! ([`dataset`]), CompILE trained on them to the plateau ([`discover`]), the segments, skills
//! and metrics read back ([`readout`]), and the model file ([`model_file`]).

pub mod dataset;
pub mod discover;
pub mod model_file;
pub mod readout;
