//! The binary's command line. This integration test is also what makes `cargo test
//! --workspace` build `zcoach-bench`, which `.ci/run` runs after the tests (issue 21, item 0:
//! CI used to run a stale binary left in its target directory).

use std::process::Command;

#[test]
fn help_names_both_benchmarks_and_bad_arguments_are_refused() {
    let bench = env!("CARGO_BIN_EXE_zcoach-bench");
    let help = Command::new(bench).arg("--help").output().expect("runs");
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(help.status.success());
    assert!(text.contains("all") && text.contains("live"), "{text}");
    let bad = Command::new(bench)
        .args(["live", "--rates", "fast"])
        .output()
        .expect("runs");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--rates"));
}
