//! What the examples share: the circuit and trial time limit from the command line.

use zcoach_core::track::Track;

/// `[TRACK.xodr [TIME_LIMIT]]`: the OpenDRIVE file (default: the embedded Z-Park) and the trial
/// time limit in seconds (default: the paper's 180 s).
pub fn track_and_limit() -> Result<(Track, f64), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let track = match args.first() {
        Some(path) => Track::from_xodr(path, &std::fs::read_to_string(path)?)?,
        None => Track::default_circuit(),
    };
    let limit: f64 = args.get(1).map_or(Ok(180.0), |s| s.parse())?;
    Ok((track, limit))
}
