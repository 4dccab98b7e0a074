//! A wheel or pad's captured event stream, replayed in real time as if the device were
//! plugged in: the text `evemu-record /dev/input/eventN > wheel.evemu` writes (libevdev's
//! evemu tools, which labs already use to capture and share devices). The device's name
//! (`N:`), its axes' ranges (`A: code min max fuzz flat resolution`) and its events (`E: seconds
//! type code value`) are read; the other lines (`#` comments, `I:`, `P:`, `B:`) are skipped.
//! Event times count from the stream's first event; the replay starts with its first poll.

use crate::evdev::{Event, Ranges, decode_one};
use anyhow::{Context, Result, bail};
use std::path::Path;
use std::time::Instant;

/// The first line of every evemu file.
pub const MAGIC: &str = "# EVEMU";

/// One recorded event: seconds from the first, kind, code, value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recorded {
    pub at: f64,
    pub kind: u16,
    pub code: u16,
    pub value: i32,
}

/// A parsed capture.
#[derive(Debug, Clone)]
pub struct Capture {
    pub name: String,
    pub ranges: Ranges,
    pub events: Vec<Recorded>,
}

fn hex(field: &str, what: &str, at: &str) -> Result<u16> {
    u16::from_str_radix(field, 16).with_context(|| format!("{at}: {what} {field:?} is not hex"))
}

impl Capture {
    /// Reads an evemu text; the error names the line.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        if !text.starts_with(MAGIC) {
            bail!("{file}: not an evemu capture (no \"{MAGIC}\" first line)");
        }
        let mut capture = Capture {
            name: String::new(),
            ranges: Ranges::default(),
            events: Vec::new(),
        };
        let mut first: Option<f64> = None;
        for (i, line) in text.lines().enumerate() {
            let at = format!("{file} line {}", i + 1);
            // A comment may follow an event (evemu-record writes one after each).
            let line = line.split('#').next().unwrap_or("").trim();
            let fields: Vec<&str> = line.split_whitespace().collect();
            match fields.first().copied() {
                Some("N:") => capture.name = line[2..].trim().to_string(),
                Some("A:") => {
                    if fields.len() < 4 {
                        bail!("{at}: an axis needs code, min and max");
                    }
                    let code = hex(fields[1], "axis code", &at)?;
                    let num = |f: &str| {
                        f.parse::<i32>()
                            .with_context(|| format!("{at}: {f:?} is not a number"))
                    };
                    capture
                        .ranges
                        .insert(code, num(fields[2])?, num(fields[3])?);
                }
                Some("E:") => {
                    if fields.len() != 5 {
                        bail!("{at}: an event is `E: seconds type code value`");
                    }
                    let t: f64 = fields[1]
                        .parse()
                        .with_context(|| format!("{at}: time {:?} is not a number", fields[1]))?;
                    let value: i32 = fields[4]
                        .parse()
                        .with_context(|| format!("{at}: value {:?} is not a number", fields[4]))?;
                    let first = *first.get_or_insert(t);
                    if t < first || capture.events.last().is_some_and(|e| t - first < e.at) {
                        bail!("{at}: events go back in time");
                    }
                    capture.events.push(Recorded {
                        at: t - first,
                        kind: hex(fields[2], "type", &at)?,
                        code: hex(fields[3], "code", &at)?,
                        value,
                    });
                }
                _ => {}
            }
        }
        if capture.events.is_empty() {
            bail!("{file}: the capture has no events (E: lines)");
        }
        if capture.name.is_empty() {
            capture.name = file.to_string();
        }
        Ok(capture)
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }
}

/// A capture played back on the wall clock.
pub struct Replay {
    capture: Capture,
    next: usize,
    started: Option<Instant>,
}

impl Replay {
    pub fn new(capture: Capture) -> Self {
        Self {
            capture,
            next: 0,
            started: None,
        }
    }

    /// The events whose time has come since the last call; after the last, the device is
    /// still (its values hold).
    pub fn poll(&mut self, mut each: impl FnMut(Event)) {
        let elapsed = self.started.get_or_insert_with(Instant::now).elapsed();
        let now = elapsed.as_secs_f64();
        while let Some(e) = self.capture.events.get(self.next) {
            if e.at > now {
                break;
            }
            if let Some(event) = decode_one(e.kind, e.code, e.value, &self.capture.ranges) {
                each(event);
            }
            self.next += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHEEL: &str = "# EVEMU 1.3\n\
        # Kernel: 6.8.0\n\
        N: Logitech G29 Driving Force Racing Wheel\n\
        I: 0003 046d c24f 0111\n\
        A: 00 0 65535 3 0 0\n\
        A: 02 0 255 0 0 0\n\
        E: 100.250000 0003 0000 65535\t# EV_ABS / ABS_X 65535\n\
        E: 100.250000 0000 0000 0000\t# SYN_REPORT\n\
        E: 100.750000 0001 013b 0001\n\
        E: 100.800000 0001 013b 0000\n";

    #[test]
    fn a_capture_reads_its_name_ranges_and_events() {
        let c = Capture::parse(WHEEL, "g29.evemu").unwrap();
        assert_eq!(c.name, "Logitech G29 Driving Force Racing Wheel");
        assert_eq!(c.events.len(), 4);
        assert_eq!(c.events[2].at, 0.5);
        assert_eq!(c.events[2].code, 0x13b);
        assert_eq!(c.ranges.normalise(0, 65535), 1.0);
        let mut seen = Vec::new();
        let mut replay = Replay::new(c);
        replay.poll(|e| seen.push(e));
        assert_eq!(
            seen,
            [Event::Axis {
                code: 0,
                value: 1.0
            }],
            "at once, only the first instant's events"
        );
    }

    #[test]
    fn bad_captures_are_refused_naming_the_line() {
        for (text, says) in [
            ("E: 0 3 0 1\n", "not an evemu capture"),
            ("# EVEMU 1.3\nE: 0.1 0003 0000\n", "line 2: an event is"),
            ("# EVEMU 1.3\nE: x 0003 0000 1\n", "line 2: time \"x\""),
            (
                "# EVEMU 1.3\nE: 1.0 0003 0000 1\nE: 0.5 0003 0000 1\n",
                "line 3: events go back in time",
            ),
            ("# EVEMU 1.3\nA: zz 0 1 0 0 0\n", "line 2: axis code \"zz\""),
            ("# EVEMU 1.3\nN: x\n", "no events"),
        ] {
            let e = format!("{:#}", Capture::parse(text, "f.evemu").unwrap_err());
            assert!(e.contains(says), "{says:?} in {e}");
        }
    }
}
