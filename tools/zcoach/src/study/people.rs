//! What a study with people adds to `study report`: the post-study questionnaire's answers
//! (kept beside each recording by `zcoach questionnaire`) read back into the paper's Fig. 5
//! (right), and the free-text answers listed. Simulated participants answer nothing: the
//! report says how many answered.

use crate::questionnaire_cmd::read_answers;
use anyhow::Result;
use std::path::Path;
use zcoach_core::analysis::ratings::{
    ASSISTANCE_CHALLENGE, ASSISTANCE_HELPFUL, PRACTICE_CHALLENGE, PRACTICE_HELPFUL, RatingRow,
    Ratings,
};
use zcoach_core::protocol::questionnaire::Answer;

/// One participant's answers as the report uses them.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Answered {
    pub participant: String,
    /// The four ratings of Fig. 5, when all four were answered.
    #[serde(skip)]
    pub ratings: Option<Ratings>,
    /// The free-text answers (item id, text), in the form's order of ids.
    pub texts: Vec<(String, String)>,
    pub complete: bool,
}

/// The answers beside `recording`, with the participant's conditions (`strong-sa/skill-sa`).
pub fn answered(recording: &Path, condition: &str) -> Result<Option<Answered>> {
    let Some(a) = read_answers(recording)? else {
        return Ok(None);
    };
    let number = |id: &str| match a.answers.get(id) {
        Some(Answer::Number(v)) => Some(*v),
        _ => None,
    };
    let (stage2, stage4) = crate::metrics_cmd::condition_parts(condition);
    let ratings = (|| {
        Some(Ratings {
            stage2: stage2.to_string(),
            stage4: stage4.to_string(),
            assistance: [number(ASSISTANCE_HELPFUL)?, number(ASSISTANCE_CHALLENGE)?],
            practice: [number(PRACTICE_HELPFUL)?, number(PRACTICE_CHALLENGE)?],
        })
    })();
    let texts = a
        .answers
        .iter()
        .filter_map(|(id, answer)| match answer {
            Answer::Text(t) if !t.trim().is_empty() => Some((id.clone(), t.clone())),
            _ => None,
        })
        .collect();
    Ok(Some(Answered {
        participant: a.participant,
        ratings,
        texts,
        complete: a.complete,
    }))
}

fn rated(r: &Option<zcoach_core::analysis::ratings::Rated>) -> String {
    match r {
        Some(r) => match (r.low, r.high) {
            (Some(l), Some(h)) => format!("{:.2} [{l:.2}, {h:.2}]", r.mean),
            _ => format!("{:.2}", r.mean),
        },
        None => "-".into(),
    }
}

fn test(r: &RatingRow) -> String {
    match (r.t, r.df, r.p) {
        (Some(t), Some(df), Some(p)) => format!(
            "t({df:.0}) = {t:+.2}, p = {p:.4}{}",
            if p < 0.05 { " *" } else { "" }
        ),
        _ => "-".into(),
    }
}

/// A row's cells: group, question, n, the two ratings, the paired test.
fn cells(r: &RatingRow) -> [String; 6] {
    [
        r.group.clone(),
        r.question.to_string(),
        r.n.to_string(),
        rated(&r.assistance),
        rated(&r.practice),
        test(r),
    ]
}

/// The figure as text, or the line that says nobody answered.
pub fn print(rows: &[RatingRow], answered: &[Answered], participants: usize) {
    let both = answered.iter().filter(|a| a.ratings.is_some()).count();
    println!(
        "Post-study questionnaire (Fig. 5 right): {} of {participants} participants answered, {both} rated both the assistance and the practice",
        answered.len()
    );
    if rows.is_empty() {
        println!("  (no ratings: simulated participants answer nothing)");
        return;
    }
    println!(
        "  1 = not at all ... 5 = very; means with 95 % t intervals; Student's paired t-test, assistance (stage 2) against practice (stage 4)"
    );
    println!(
        "  {:<24} {:<10} {:>3}  {:<22} {:<22} paired test",
        "group", "question", "n", "stage-2 assistance", "stage-4 practice"
    );
    for r in rows {
        let [group, question, n, assistance, practice, test] = cells(r);
        println!("  {group:<24} {question:<10} {n:>3}  {assistance:<22} {practice:<22} {test}");
    }
    let texts: Vec<_> = answered
        .iter()
        .flat_map(|a| a.texts.iter().map(move |(id, t)| (&a.participant, id, t)))
        .collect();
    if !texts.is_empty() {
        println!("  free-text answers:");
        for (who, id, text) in texts {
            println!("    {who} {id}: {text}");
        }
    }
}

/// The figure as markdown, for the report's rerun text view.
pub fn markdown(rows: &[RatingRow], answered: usize, participants: usize) -> String {
    let mut md = format!(
        "\n## Post-study questionnaire (Fig. 5 right): {answered} of {participants} answered\n\n"
    );
    if rows.is_empty() {
        return md + "No ratings: simulated participants answer nothing.\n";
    }
    md += "| group | question | n | stage-2 assistance | stage-4 practice | paired test |\n\
           |---|---|---|---|---|---|\n";
    for r in rows {
        md += &format!("| {} |\n", cells(r).join(" | "));
    }
    md
}
