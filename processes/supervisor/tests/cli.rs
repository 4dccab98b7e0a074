//! The binary's command line: help works, a bad study config is refused with its path.
//! (This integration test also makes `cargo test` build the binary for the system tests.)

#[test]
fn help_and_bad_config() {
    zcoach_system_tests::help_and_bad_study(env!("CARGO_BIN_EXE_zcoach-supervisor"), &[]);
}

/// A live-view sink that can never work is refused before anything starts: no recording, no
/// log folder, no process (item 9 of issue 21: the viewer used to fail mid-session).
#[test]
fn a_view_that_can_never_work_is_refused_before_the_session_starts() {
    let out = std::env::temp_dir().join(format!("sup-view-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let taken = out.join("taken.rrd");
    std::fs::write(&taken, b"mine").unwrap();
    let taken = taken.display().to_string();
    for (flag, value, says) in [
        ("--view", "foo.txt", "give spawn"),
        ("--view", "rerun+http://", "no host"),
        (
            "--experimenter-view",
            "rerun+http://lab:port/proxy",
            "not 1 to 65535",
        ),
        ("--view", taken.as_str(), "exists already"),
        ("--view", "/nowhere/at/all/x.rrd", "no folder"),
    ] {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_zcoach-supervisor"))
            .args(["--session", &format!("viewcheck-{}", std::process::id())])
            .arg("--out")
            .arg(&out)
            .args([flag, value])
            .output()
            .expect("supervisor runs");
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{flag} {value}: {err}");
        assert!(
            err.contains(flag) && err.contains(says),
            "{flag} {value}: {err}"
        );
        assert!(
            !out.join("logs").exists(),
            "{flag} {value}: a session started"
        );
    }
    assert_eq!(std::fs::read(out.join("taken.rrd")).unwrap(), b"mine");
    std::fs::remove_dir_all(&out).unwrap();
}
