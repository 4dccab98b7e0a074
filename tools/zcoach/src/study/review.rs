//! `zcoach study review DIR --out REVIEW`: a blinded review set for a human coach, as the
//! paper's Fig. 4 had one (a professional coach ranked the skills from screen recordings of
//! stages 1-3). Per participant a rerun recording named by a code (`REVIEW/R01.rrd`), with no
//! participant id, condition or chooser in it; a rankings sheet to fill in
//! (`REVIEW/rankings.csv`: code, first, second, third skill); and the key that maps the codes
//! back to the recordings beside the set, not in it (`REVIEW.key.csv`: the experimenter keeps
//! it). The codes are in an order of their own (a digest of the seed and the recording's
//! name), so their order says nothing of the participants'.

use super::rankings::{KEY_HEADER, Ranked, SHEET_HEADER, read_key, read_sheet};
use anyhow::{Context, Result, bail};
use clap::Args;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct ReviewArgs {
    /// A study directory, or session recordings (.mcap).
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// The review set's directory (new: an existing one is refused); the key goes beside it
    /// as OUT.key.csv.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the codes' order.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// What the review set says to the coach who opens it.
const INSTRUCTIONS: &str = "Z-COACH review set\n\n\
Each R*.rrd is one driver's first three stages (drive alone; drive with assistance; drive \
alone again): the car on the track, the path it drove, its speed, and the driver's own \
steering, throttle and brake. Open one with `rerun R01.rrd`.\n\n\
For each driver, write in rankings.csv which skill the driver should practise first, second \
and third: steer, throttle or brake, each once. Keep the first column (the code) as it is.\n";

/// The key file beside the review directory: `REVIEW.key.csv`.
pub fn key_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(".key.csv");
    PathBuf::from(name)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

pub fn run(args: ReviewArgs) -> Result<()> {
    let list = super::report::files(&args.paths)?;
    let key_file = key_path(&args.out);
    if args.out.exists() {
        bail!(
            "{} exists already: a review set is written to a new directory",
            args.out.display()
        );
    }
    if key_file.exists() {
        bail!(
            "{} exists already: refusing to overwrite a review key",
            key_file.display()
        );
    }
    // Codes in the order of a digest of the seed and the file's name.
    let mut order: Vec<([u8; 32], &PathBuf)> = list
        .iter()
        .map(|f| {
            let mut h = Sha256::new();
            h.update(b"z-coach review codes v1\0");
            h.update(args.seed.to_le_bytes());
            h.update(file_name(f).as_bytes());
            (h.finalize().into(), f)
        })
        .collect();
    order.sort();
    let width = list.len().to_string().len().max(2);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut key = csv::Writer::from_path(&key_file)
        .with_context(|| format!("cannot write {}", key_file.display()))?;
    key.write_record(KEY_HEADER)?;
    let sheet_path = args.out.join("rankings.csv");
    let mut sheet = csv::Writer::from_path(&sheet_path)
        .with_context(|| format!("cannot write {}", sheet_path.display()))?;
    sheet.write_record(SHEET_HEADER)?;
    let bar = crate::progress::bar(list.len() as u64, "blinding");
    for (k, (_, file)) in order.iter().enumerate() {
        let code = format!("R{:0width$}", k + 1);
        let rec = zcoach_recording::Recording::read(file)?;
        let world = crate::recording::world(&rec, file, None)?;
        let scenery = zcoach_rerun::Scenery::new(&world.track, &[]);
        let rrd = args.out.join(format!("{code}.rrd"));
        crate::rrd_file::save(&rrd, &code, |stream| {
            zcoach_rerun::review::log_review(stream, &rec, &scenery, world.period, &code)
        })?;
        key.write_record([code.as_str(), file_name(file).as_str()])?;
        sheet.write_record([code.as_str(), "", "", ""])?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    key.flush()?;
    sheet.flush()?;
    std::fs::write(args.out.join("README.txt"), INSTRUCTIONS)?;
    println!(
        "review set: {} ({} recordings, rankings.csv to fill in, README.txt for the coach)",
        args.out.display(),
        list.len()
    );
    println!(
        "key: {} (keep it apart from the set; give it to `zcoach study report --rankings {} --key {}`)",
        key_file.display(),
        sheet_path.display(),
        key_file.display()
    );
    Ok(())
}

/// The filled sheet read through the key, beside each ranked participant's choices (the
/// report's rows by recording file). Refused: a bad sheet (naming the row), a key that names a
/// recording not among the report's.
pub fn ranked(
    sheet: &Path,
    key: &Path,
    choices: &[super::agreement::ChoiceRow],
) -> Result<Vec<Ranked>> {
    let key_map = read_key(key)?;
    let rankings = read_sheet(sheet, &key_map)?;
    let by_file: BTreeMap<String, &super::agreement::ChoiceRow> = choices
        .iter()
        .map(|c| (file_name(Path::new(&c.file)), c))
        .collect();
    let mut out = Vec::new();
    for (code, skills) in &rankings {
        let recording = &key_map[code];
        let Some(choice) = by_file.get(recording) else {
            bail!(
                "{}: {code} is {recording}, which is not among the recordings reported on (or it has no stage 4)",
                key.display()
            );
        };
        out.push(Ranked {
            stage2: choice.stage2.clone(),
            choices: choice.skill,
            coach_first: skills[0].code(),
        });
    }
    Ok(out)
}
