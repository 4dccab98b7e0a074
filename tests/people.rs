//! A study with people, end to end: three participants, each a scripted person at a terminal,
//! drive the shortened protocol in real time (a gate before each trial, Enter to start), and
//! answer the post-study questionnaire when their session ends; a blinded review set is made
//! for a human coach, whose filled rankings sheet `study report` reads back beside the
//! answers: the paper's Fig. 4 (the choosers' first skill against the coach's) and Fig. 5
//! right (the assistance and the practice rated, the paired t-test).

use std::process::Command;
use std::time::Duration;
use zcoach_system_tests::pty::*;
use zcoach_system_tests::*;

/// One participant's session: Enter at every gate, the throttle held a little in each trial,
/// then the questionnaire with these ratings (assistance helpful, challenge; practice
/// helpful, challenge).
fn drive_and_answer(dir: &std::path::Path, study: &std::path::Path, who: &str, rated: [u8; 4]) {
    let mut pty = PtySession::start_in(dir, study, who, "people", true, &[]);
    pty.wait_for("running", 1);
    for n in 1..=5 {
        pty.open_gate(n);
        hold(&mut pty, 'A', Duration::from_millis(800));
        pty.wait_for("Lane invasions:", n);
    }
    pty.wait_for("(14 questions)", 1);
    let [ah, ac, ph, pc] = rated.map(|r| r.to_string());
    let answers = [
        who,
        "yes",
        "no",
        "no",
        "3",
        "1",
        "it steered with me",
        &ah,
        &ac,
        &ph,
        &pc,
        "braking runs",
        "look further ahead",
        "none",
    ];
    for (k, a) in answers.iter().enumerate() {
        pty.wait_for(&format!("{}. ", k + 1), 1);
        pty.send(format!("{a}\r").as_bytes());
    }
    let (status, shown, _, rec) = pty.end();
    assert_eq!(status.code(), Some(0), "{shown}");
    assert!(shown.contains("thank you: the answers are in"), "{shown}");
    assert!(rec.truths.is_empty(), "a person has no truth");
}

fn zcoach(args: &[&str]) -> String {
    let out = Command::new(bin("zcoach")).args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "zcoach {args:?}: {text}");
    text
}

#[test]
fn three_people_a_review_and_the_report_of_figures_4_and_5() {
    let dir = scratch("people");
    let study_dir = dir.join("study");
    std::fs::create_dir_all(&study_dir).unwrap();
    // Trials of 3 s, coached practice (so the live coach chooses a skill).
    let study = short_study(&dir, 3.0, 3.0, "skill-sa");
    for (who, rated) in [
        ("P-01", [4, 2, 5, 3]),
        ("P-02", [3, 3, 5, 4]),
        ("P-03", [5, 1, 4, 4]),
    ] {
        drive_and_answer(&study_dir, &study, who, rated);
    }
    let _ = std::fs::remove_dir_all(study_dir.join("logs"));
    // The review set: codes, a sheet, the key apart.
    let review = dir.join("review");
    let d = |p: &std::path::Path| p.display().to_string();
    let said = zcoach(&["study", "review", &d(&study_dir), "--out", &d(&review)]);
    assert!(said.contains("3 recordings"), "{said}");
    let key_file = dir.join("review.key.csv");
    let key = std::fs::read_to_string(&key_file).unwrap();
    assert_eq!(key.lines().count(), 4, "{key}");
    for code in ["R01", "R02", "R03"] {
        assert!(review.join(format!("{code}.rrd")).exists());
    }
    assert!(
        std::fs::read_dir(&review).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("key")),
        "the key is not in the set"
    );
    // The coach's rankings: brake first for everyone.
    let sheet = std::fs::read_to_string(review.join("rankings.csv")).unwrap();
    let filled: String = sheet
        .lines()
        .map(|l| {
            if l.starts_with("code") {
                format!("{l}\n")
            } else {
                format!("{},brake,steer,throttle\n", &l[..3])
            }
        })
        .collect();
    let filled_path = dir.join("filled.csv");
    std::fs::write(&filled_path, filled).unwrap();
    let report = zcoach(&[
        "study",
        "report",
        &d(&study_dir),
        "--rankings",
        &d(&filled_path),
        "--key",
        &d(&key_file),
    ]);
    // Fig. 4: three ranked, each chooser over them.
    assert!(
        report.contains("against a human coach's first skill (Fig. 4")
            && report.contains("3 participants ranked"),
        "{report}"
    );
    let live: usize = report
        .lines()
        .filter(|l| l.starts_with("coach live ("))
        .map(|l| {
            l.split_whitespace()
                .nth(3)
                .unwrap()
                .parse::<usize>()
                .unwrap()
        })
        .sum();
    assert_eq!(live, 3, "the live coach chose for all three: {report}");
    assert!(report.contains("eq. 3 by channel offline"), "{report}");
    assert!(
        !report.contains("the truth's weakest channel"),
        "people have no truth: {report}"
    );
    // Fig. 5: helpfulness 4, 3, 5 against 5, 5, 4: differences -1, -2, 1, mean -2/3,
    // sd 1.528, t(2) = -0.756; challenge 2, 3, 1 against 3, 4, 4: -1, -1, -3, t(2) = -2.500.
    assert!(
        report.contains("3 of 3 participants answered, 3 rated both"),
        "{report}"
    );
    let row = |group: &str, question: &str| {
        report
            .lines()
            .find(|l| l.trim_start().starts_with(group) && l.contains(question))
            .unwrap_or_else(|| panic!("no {group} {question} row: {report}"))
            .to_string()
    };
    let helpful = row("stage 4: skill-sa", "helpful");
    assert!(helpful.contains("t(2) = -0.76"), "{helpful}");
    assert!(helpful.contains("4.00 ["), "{helpful}");
    let challenge = row("stage 4: skill-sa", "challenge");
    assert!(challenge.contains("t(2) = -2.50"), "{challenge}");
    assert!(
        report.contains("P-02 learned: look further ahead"),
        "{report}"
    );
}
