//! The writing commands on a full disk (issue 21, item 4): `mcap recover`, `rerun --save` and
//! `export parquet` each end with a one-line error naming the disk's error, exit 1, and leave
//! nothing of what they made (no `.recovering-PID`, no `.partial`, no empty folder). The disk
//! is a 64 kB tmpfs mounted in a user namespace of the test's own.

use std::process::Command;
use zcoach_system_tests::*;

const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../recordings/sample/P-05-sample.mcap"
);

/// Runs `zcoach ARGS` (with `{disk}` standing for the mounted folder) on a 64 kB disk; returns
/// its exit code, its stderr and what was left on the disk.
fn on_a_full_disk(args: &str) -> (i32, String, String) {
    let dir = scratch("full-disk-tools");
    let disk = dir.join("disk");
    std::fs::create_dir_all(&disk).unwrap();
    let script = format!(
        "mount -t tmpfs -o size=64k none {disk} || exit 99; \
         {zcoach} {args} 2>{err}; echo $? > {code}; ls -A1R {disk} | grep -v '^$' | grep -v ':$' > {left}; true",
        disk = disk.display(),
        zcoach = bin("zcoach").display(),
        args = args.replace("{disk}", &disk.display().to_string()),
        err = dir.join("err").display(),
        code = dir.join("code").display(),
        left = dir.join("left").display(),
    );
    let o = Command::new("unshare")
        .args(["-Urm", "sh", "-c", &script])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    (
        read("code").trim().parse().unwrap(),
        read("err"),
        read("left"),
    )
}

fn assert_clean_failure(args: &str) {
    let (code, err, left) = on_a_full_disk(args);
    assert_eq!(code, 1, "{args}: {err}");
    assert!(err.contains("No space left on device"), "{args}: {err}");
    assert!(!err.contains("panicked"), "{args}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args}: not one line: {err}");
    assert!(left.trim().is_empty(), "{args}: left on the disk: {left}");
}

#[test]
fn writing_commands_on_a_full_disk_fail_in_one_line_and_leave_nothing() {
    if !can_mount_tmpfs() {
        eprintln!("SKIPPED: this machine does not let a test mount a tmpfs (unshare -Urm)");
        return;
    }
    assert_clean_failure(&format!("mcap recover {SAMPLE} -o {{disk}}/r.mcap"));
    assert_clean_failure(&format!("rerun {SAMPLE} --save {{disk}}/x.rrd"));
    assert_clean_failure(&format!("export parquet {SAMPLE} --out {{disk}}/pq"));
}
