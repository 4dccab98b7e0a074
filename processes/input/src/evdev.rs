//! Game controllers and wheels read straight from the kernel's event devices
//! (`/dev/input/event*`), with no system library: the name, the absolute axes and their ranges
//! by `ioctl`, the events by `read`. (gilrs did this through libudev, which a fresh machine
//! does not have; the build needed `libudev-dev`.)
//!
//! Axis values are normalised to [-1, 1] over the range the device reports for the axis,
//! which is what the mapping files' `from` and `to` are written in.

use anyhow::{Context, Result};
use nix::libc;
use std::collections::HashMap;
use std::fs::File;
use std::io::{ErrorKind, Read};
use std::os::fd::AsRawFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

/// evdev event types.
pub const EV_KEY: u16 = 1;
pub const EV_ABS: u16 = 3;
/// The highest absolute axis code (`ABS_MAX`).
const ABS_MAX: usize = 0x3f;

nix::ioctl_read_buf!(eviocgname, b'E', 0x06, u8);
nix::ioctl_read_buf!(eviocgbit_types, b'E', 0x20, u8);
nix::ioctl_read_buf!(eviocgbit_abs, b'E', 0x20 + EV_ABS as u8, u8);

/// `EVIOCGABS(axis)`: the axis's range (its number is part of the request).
fn abs_info(fd: i32, axis: u8) -> Option<libc::input_absinfo> {
    let request = nix::request_code_read!(
        b'E',
        0x40 + axis,
        std::mem::size_of::<libc::input_absinfo>()
    );
    // SAFETY: the kernel writes one input_absinfo into `info` for this request.
    let mut info: libc::input_absinfo = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::ioctl(fd, request as _, &mut info) };
    (r >= 0).then_some(info)
}

/// One input event as the mapping sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// An absolute axis moved: its code and the value normalised to [-1, 1].
    Axis { code: u16, value: f64 },
    /// A button went down.
    Pressed { code: u16 },
}

/// The range of each absolute axis, and the normalisation over it.
#[derive(Debug, Clone, Default)]
pub struct Ranges(HashMap<u16, (i32, i32)>);

impl Ranges {
    pub fn insert(&mut self, code: u16, min: i32, max: i32) {
        self.0.insert(code, (min, max));
    }

    /// `raw` on [min, max] as [-1, 1] (an axis without a range: the raw value).
    pub fn normalise(&self, code: u16, raw: i32) -> f64 {
        match self.0.get(&code) {
            Some(&(min, max)) if max > min => {
                2.0 * (f64::from(raw) - f64::from(min)) / (f64::from(max) - f64::from(min)) - 1.0
            }
            _ => f64::from(raw),
        }
    }
}

/// One event of `kind` as the mapping sees it (a release, a sync or another kind: none).
pub fn decode_one(kind: u16, code: u16, value: i32, ranges: &Ranges) -> Option<Event> {
    match kind {
        EV_ABS => Some(Event::Axis {
            code,
            value: ranges.normalise(code, value),
        }),
        EV_KEY if value == 1 => Some(Event::Pressed { code }),
        _ => None,
    }
}

/// The events in `bytes` (whole `input_event` records), in order.
pub fn decode(bytes: &[u8], ranges: &Ranges, mut each: impl FnMut(Event)) {
    const SIZE: usize = std::mem::size_of::<libc::input_event>();
    for record in bytes.chunks_exact(SIZE) {
        // SAFETY: input_event is plain old data; any bytes are a valid value.
        let ev: libc::input_event =
            unsafe { std::ptr::read_unaligned(record.as_ptr().cast::<libc::input_event>()) };
        if let Some(e) = decode_one(ev.type_, ev.code, ev.value, ranges) {
            each(e);
        }
    }
}

/// Where a device's events come from.
enum Feed {
    /// The kernel's event device (non-blocking reads), with the bytes of an event split
    /// between two reads.
    Kernel { file: File, pending: Vec<u8> },
    /// A captured stream played back (`evemu`).
    Replay(crate::evemu::Replay),
}

/// An opened controller.
pub struct Device {
    feed: Feed,
    pub name: String,
    pub path: PathBuf,
    ranges: Ranges,
}

impl Device {
    /// Opens `path` (non-blocking) if it is a device with absolute axes.
    fn open(path: &Path) -> Option<Self> {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)
            .ok()?;
        let fd = file.as_raw_fd();
        let mut types = [0u8; 4];
        // SAFETY: the buffer outlives the call; the kernel writes at most its length.
        unsafe { eviocgbit_types(fd, &mut types) }.ok()?;
        if types[0] & (1 << EV_ABS) == 0 {
            return None;
        }
        let mut axes = [0u8; ABS_MAX / 8 + 1];
        // SAFETY: as above.
        unsafe { eviocgbit_abs(fd, &mut axes) }.ok()?;
        let mut ranges = Ranges::default();
        for code in 0..=ABS_MAX as u8 {
            if axes[code as usize / 8] & (1 << (code % 8)) != 0
                && let Some(info) = abs_info(fd, code)
            {
                ranges.insert(u16::from(code), info.minimum, info.maximum);
            }
        }
        let mut name = [0u8; 256];
        // SAFETY: as above.
        let name = match unsafe { eviocgname(fd, &mut name) } {
            Ok(_) => {
                let end = name.iter().position(|&b| b == 0).unwrap_or(name.len());
                String::from_utf8_lossy(&name[..end]).into_owned()
            }
            Err(_) => path.display().to_string(),
        };
        Some(Self {
            feed: Feed::Kernel {
                file,
                pending: Vec::new(),
            },
            name,
            path: path.to_path_buf(),
            ranges,
        })
    }

    /// The device at `path`: an event device (`/dev/input/eventN`), or a stream captured by
    /// `evemu-record`, replayed in real time.
    pub fn at(path: &Path) -> Result<Self> {
        let mut head = [0u8; crate::evemu::MAGIC.len()];
        let is_capture = File::open(path)
            .and_then(|mut f| f.read_exact(&mut head))
            .is_ok_and(|()| head == crate::evemu::MAGIC.as_bytes());
        if is_capture {
            let capture = crate::evemu::Capture::load(path)?;
            return Ok(Self {
                name: capture.name.clone(),
                ranges: capture.ranges.clone(),
                path: path.to_path_buf(),
                feed: Feed::Replay(crate::evemu::Replay::new(capture)),
            });
        }
        Self::open(path).with_context(|| {
            format!(
                "{}: not an event device with axes (nor an evemu capture)",
                path.display()
            )
        })
    }

    /// Every event device with absolute axes that this process may read, by path.
    pub fn all() -> Vec<Self> {
        let mut paths: Vec<PathBuf> = std::fs::read_dir("/dev/input")
            .map(|d| {
                d.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| {
                        p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with("event"))
                    })
                    .collect()
            })
            .unwrap_or_default();
        paths.sort();
        paths.iter().filter_map(|p| Self::open(p)).collect()
    }

    /// The events that arrived since the last call (never blocks).
    pub fn poll(&mut self, mut each: impl FnMut(Event)) -> Result<()> {
        let (file, pending) = match &mut self.feed {
            Feed::Replay(r) => {
                r.poll(each);
                return Ok(());
            }
            Feed::Kernel { file, pending } => (file, pending),
        };
        let mut buf = [0u8; 64 * std::mem::size_of::<libc::input_event>()];
        loop {
            match file.read(&mut buf) {
                Ok(0) => return Ok(()),
                Ok(n) => {
                    pending.extend_from_slice(&buf[..n]);
                    let whole = pending.len() / std::mem::size_of::<libc::input_event>()
                        * std::mem::size_of::<libc::input_event>();
                    decode(&pending[..whole], &self.ranges, &mut each);
                    pending.drain(..whole);
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => {
                    return Err(e).with_context(|| {
                        format!("reading {} ({})", self.path.display(), self.name)
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(type_: u16, code: u16, value: i32) -> Vec<u8> {
        // SAFETY: input_event is plain old data.
        let mut ev: libc::input_event = unsafe { std::mem::zeroed() };
        ev.type_ = type_;
        ev.code = code;
        ev.value = value;
        let bytes = unsafe {
            std::slice::from_raw_parts(
                (&ev as *const libc::input_event).cast::<u8>(),
                std::mem::size_of::<libc::input_event>(),
            )
        };
        bytes.to_vec()
    }

    #[test]
    fn kernel_events_become_normalised_axes_and_presses() {
        // A G29-like device: the wheel 0..65535, a pedal 0..255.
        let mut ranges = Ranges::default();
        ranges.insert(0x00, 0, 65535);
        ranges.insert(0x02, 0, 255);
        let mut bytes = event(EV_ABS, 0x00, 0);
        bytes.extend(event(EV_ABS, 0x02, 255));
        bytes.extend(event(0, 0, 0)); // SYN_REPORT: ignored
        bytes.extend(event(EV_KEY, 0x13a, 1));
        bytes.extend(event(EV_KEY, 0x13a, 0)); // the release: ignored
        bytes.extend(event(EV_ABS, 0x02, 0));
        let mut seen = Vec::new();
        decode(&bytes, &ranges, |e| seen.push(e));
        assert_eq!(
            seen,
            vec![
                Event::Axis {
                    code: 0x00,
                    value: -1.0
                },
                Event::Axis {
                    code: 0x02,
                    value: 1.0
                },
                Event::Pressed { code: 0x13a },
                Event::Axis {
                    code: 0x02,
                    value: -1.0
                },
            ]
        );
        assert!((ranges.normalise(0x00, 32767) - 0.0).abs() < 1e-4);
    }

    #[test]
    fn a_device_that_is_not_one_is_not_opened() {
        // A regular file has no event-device ioctls.
        let path = std::env::temp_dir().join(format!("not-an-evdev-{}", std::process::id()));
        std::fs::write(&path, event(EV_ABS, 0, 1)).unwrap();
        assert!(Device::open(&path).is_none());
        let _ = std::fs::remove_file(&path);
    }
}
