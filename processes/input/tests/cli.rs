//! The binary's command line: help works, a bad study config is refused with its path.
//! (This integration test also makes `cargo test` build the binary for the system tests.)

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_zcoach-input");

#[test]
fn help_and_bad_config() {
    let help = Command::new(BIN).arg("--help").output().unwrap();
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).contains("--session"));
    let dir = std::env::temp_dir().join(format!("zcoach-input-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "stage2 = []\n").unwrap();
    let out = Command::new(BIN)
        .args(["--session", "cli-test"])
        .arg("--study")
        .arg(&bad)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("bad.toml") && stderr.contains("stage2"),
        "{stderr}"
    );
}
