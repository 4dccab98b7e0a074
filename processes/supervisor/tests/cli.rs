//! The binary's command line: help works, a bad study config is refused with its path.
//! (This integration test also makes `cargo test` build the binary for the system tests.)

#[test]
fn help_and_bad_config() {
    zcoach_system_tests::help_and_bad_study(env!("CARGO_BIN_EXE_zcoach-supervisor"), &[]);
}
