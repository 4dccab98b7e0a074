//! The binary's command line: help works, a bad study config is refused with its path, and
//! no recording is left behind. (This integration test also makes `cargo test` build the
//! binary for the system tests.)

#[test]
fn help_and_bad_config() {
    let out =
        std::env::temp_dir().join(format!("zcoach-logger-refused-{}.mcap", std::process::id()));
    zcoach_system_tests::help_and_bad_study(
        env!("CARGO_BIN_EXE_zcoach-logger"),
        &["--output", out.to_str().unwrap()],
    );
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    assert!(!out.exists() && !std::path::Path::new(&partial).exists());
}
