//! The binary's command line: help works, a bad study config and a sink that cannot work are
//! refused. This integration test is also what makes `cargo test --workspace` build the
//! `zcoach-viewer` binary that the supervisor spawns in `tests/keyboard.rs` and
//! `tests/viewer.rs`: without it a fresh target directory has no viewer (issue 21, item 0).

#[test]
fn help_and_bad_config() {
    zcoach_system_tests::help_and_bad_study(
        env!("CARGO_BIN_EXE_zcoach-viewer"),
        &["--view", "x.rrd"],
    );
}

#[test]
fn a_sink_that_cannot_work_is_refused() {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_zcoach-viewer"))
        .args(["--session", "viewer-cli", "--experimenter-view", "foo.txt"])
        .output()
        .expect("viewer runs");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{err}");
    assert!(err.contains("--experimenter-view \"foo.txt\""), "{err}");
}
