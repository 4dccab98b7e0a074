//! A game controller or a steering wheel with pedals, read from its kernel event device
//! (`evdev.rs`, no system library).
//!
//! A mapping file (TOML) names the evdev axis of each channel, the normalised values at the
//! ends of its travel (every absolute axis reads [-1, 1] over the range the device reports),
//! a dead zone and a reset button; `config/input/g29.toml` is the Logitech G29's,
//! `config/input/xbox.toml` a common game pad's. Mapping is pure (`AxisMap`) and tested;
//! reading the device is `evdev::Device`.

use crate::evdev::{Device, Event};
use anyhow::{Context, Result, bail};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;
use zcoach_core::control::Controls;
use zcoach_schemas::SimState;
use zcoach_schemas::codes::InputSourceCode;

/// evdev event kinds, packed with the code into one number (`kind << 16 | code`).
const EV_KEY: u32 = crate::evdev::EV_KEY as u32;
const EV_ABS: u32 = crate::evdev::EV_ABS as u32;

/// The evdev names a mapping file may use.
fn evdev_code(name: &str) -> Option<u32> {
    let abs = [
        ("ABS_X", 0x00),
        ("ABS_Y", 0x01),
        ("ABS_Z", 0x02),
        ("ABS_RX", 0x03),
        ("ABS_RY", 0x04),
        ("ABS_RZ", 0x05),
        ("ABS_THROTTLE", 0x06),
        ("ABS_RUDDER", 0x07),
        ("ABS_WHEEL", 0x08),
        ("ABS_GAS", 0x09),
        ("ABS_BRAKE", 0x0a),
    ];
    let keys = [
        ("BTN_TRIGGER", 0x120),
        ("BTN_THUMB", 0x121),
        ("BTN_THUMB2", 0x122),
        ("BTN_TOP", 0x123),
        ("BTN_TOP2", 0x124),
        ("BTN_PINKIE", 0x125),
        ("BTN_BASE", 0x126),
        ("BTN_BASE2", 0x127),
        ("BTN_SOUTH", 0x130),
        ("BTN_EAST", 0x131),
        ("BTN_NORTH", 0x133),
        ("BTN_WEST", 0x134),
        ("BTN_SELECT", 0x13a),
        ("BTN_START", 0x13b),
    ];
    abs.iter()
        .find(|(n, _)| *n == name)
        .map(|(_, c)| (EV_ABS << 16) | c)
        .or_else(|| {
            keys.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, c)| (EV_KEY << 16) | c)
        })
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisConfig {
    /// evdev axis name (`ABS_X`, `ABS_Z`, ...).
    pub axis: String,
    /// Normalised value at one end of the travel: pedal released, or steering at full left.
    pub from: f64,
    /// Normalised value at the other end: pedal pressed, or steering at full right.
    pub to: f64,
    /// Fraction of the travel ignored at the rest position.
    #[serde(default)]
    pub deadzone: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GamepadConfig {
    /// Use the first connected device whose name contains this (any device when omitted).
    #[serde(default)]
    pub device: Option<String>,
    pub steer: AxisConfig,
    pub throttle: AxisConfig,
    pub brake: AxisConfig,
    /// Button that asks to be put back at the start during practice.
    #[serde(default)]
    pub reset_button: Option<String>,
    /// Button that says the driver is ready: the trial waiting at its gate starts.
    #[serde(default)]
    pub start_button: Option<String>,
}

/// One channel's mapping from a normalised axis value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMap {
    pub code: u32,
    from: f64,
    to: f64,
    deadzone: f64,
}

impl AxisMap {
    fn new(c: &AxisConfig, what: &str) -> Result<Self> {
        let code = evdev_code(&c.axis)
            .filter(|code| code >> 16 == EV_ABS)
            .with_context(|| {
                format!(
                    "[{what}] axis \"{}\" is not an evdev ABS_ axis name",
                    c.axis
                )
            })?;
        if !(c.from.is_finite() && c.to.is_finite()) || c.from == c.to {
            bail!("[{what}] from and to must be two different numbers");
        }
        if !(0.0..0.5).contains(&c.deadzone) {
            bail!("[{what}] deadzone must be in [0, 0.5), got {}", c.deadzone);
        }
        Ok(Self {
            code,
            from: c.from,
            to: c.to,
            deadzone: c.deadzone,
        })
    }

    /// Fraction of the travel from `from` to `to`, in [0, 1].
    fn travel(&self, raw: f64) -> f64 {
        ((raw - self.from) / (self.to - self.from)).clamp(0.0, 1.0)
    }

    /// A pedal: 0 released (within the dead zone), 1 pressed.
    pub fn pedal(&self, raw: f64) -> f64 {
        let t = self.travel(raw);
        if t <= self.deadzone {
            0.0
        } else {
            (t - self.deadzone) / (1.0 - self.deadzone)
        }
    }

    /// The wheel: +1 at full left (`from`), -1 at full right (`to`), 0 within the dead zone
    /// around the centre (the study's convention: positive steers left).
    pub fn steer(&self, raw: f64) -> f64 {
        let s = 1.0 - 2.0 * self.travel(raw);
        if s.abs() <= self.deadzone {
            0.0
        } else {
            s.signum() * (s.abs() - self.deadzone) / (1.0 - self.deadzone)
        }
    }
}

/// The three channels and the reset button of a mapping file.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    pub steer: AxisMap,
    pub throttle: AxisMap,
    pub brake: AxisMap,
    pub reset: Option<u32>,
    pub start: Option<u32>,
    pub device: Option<String>,
}

impl Mapping {
    pub fn parse(source: &str, text: &str) -> Result<Self> {
        let c: GamepadConfig =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("input mapping {source}: {e}"))?;
        let m = (|| -> Result<Self> {
            let button = |key: &str, name: &Option<String>| -> Result<Option<u32>> {
                name.as_ref()
                    .map(|name| {
                        evdev_code(name)
                            .filter(|code| code >> 16 == EV_KEY)
                            .with_context(|| format!("{key} \"{name}\" is not an evdev BTN_ name"))
                    })
                    .transpose()
            };
            let reset = button("reset_button", &c.reset_button)?;
            let start = button("start_button", &c.start_button)?;
            if reset.is_some() && reset == start {
                bail!("start_button and reset_button are the same button");
            }
            Ok(Self {
                steer: AxisMap::new(&c.steer, "steer")?,
                throttle: AxisMap::new(&c.throttle, "throttle")?,
                brake: AxisMap::new(&c.brake, "brake")?,
                reset,
                start,
                device: c.device.clone(),
            })
        })()
        .map_err(|e| anyhow::anyhow!("input mapping {source}: {e:#}"))?;
        Ok(m)
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read input mapping {}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// The command for the latest axis values (by code); an axis never moved reads as its rest.
    pub fn controls(&self, axes: &HashMap<u32, f64>) -> Controls {
        let get = |m: &AxisMap, rest: f64| axes.get(&m.code).copied().unwrap_or(rest);
        Controls {
            steer: self
                .steer
                .steer(get(&self.steer, (self.steer.from + self.steer.to) / 2.0)),
            throttle: self.throttle.pedal(get(&self.throttle, self.throttle.from)),
            brake: self.brake.pedal(get(&self.brake, self.brake.from)),
        }
    }
}

/// The connected device, read between ticks.
pub struct Gamepad {
    device: Device,
    mapping: Mapping,
    axes: HashMap<u32, f64>,
    reset_pressed: bool,
    start_pressed: bool,
}

/// The controllers this process can read, or why there are none.
pub fn connected() -> Result<Vec<Device>> {
    let devices = Device::all();
    if devices.is_empty() {
        bail!(
            "no game controller or wheel connected (none found under /dev/input; check the \
             device and its permissions: the `input` group)"
        );
    }
    Ok(devices)
}

impl Gamepad {
    /// The device the mapping names among those connected, or the one at `device` (an event
    /// device, or an evemu capture replayed).
    pub fn open(path: &Path, device: Option<&Path>) -> Result<Self> {
        let mapping = Mapping::load(path)?;
        if let Some(at) = device {
            return Ok(Self::with(Device::at(at)?, mapping));
        }
        let devices = connected()?;
        let names: Vec<String> = devices.iter().map(|d| d.name.clone()).collect();
        let device = devices
            .into_iter()
            .find(|d| {
                mapping
                    .device
                    .as_deref()
                    .is_none_or(|want| d.name.contains(want))
            })
            .with_context(|| {
                format!(
                    "no connected game controller matches \"{}\" (connected: {})",
                    mapping.device.as_deref().unwrap_or(""),
                    names.join(", ")
                )
            })?;
        Ok(Self::with(device, mapping))
    }

    fn with(device: Device, mapping: Mapping) -> Self {
        Self {
            device,
            mapping,
            axes: HashMap::new(),
            reset_pressed: false,
            start_pressed: false,
        }
    }

    fn poll(&mut self) {
        let (axes, reset, start) = (&mut self.axes, self.mapping.reset, self.mapping.start);
        let (reset_pressed, start_pressed) = (&mut self.reset_pressed, &mut self.start_pressed);
        let read = self.device.poll(|e| match e {
            Event::Axis { code, value } => {
                axes.insert((EV_ABS << 16) | u32::from(code), value);
            }
            Event::Pressed { code } => {
                let key = Some((EV_KEY << 16) | u32::from(code));
                *reset_pressed |= key == reset;
                *start_pressed |= key == start;
            }
        });
        if let Err(e) = read {
            // A device unplugged mid-session: the last values hold, the log says why.
            zcoach_runtime::elog!("zcoach-input: {e:#}");
        }
    }
}

impl super::sources::Source for Gamepad {
    fn code(&self) -> InputSourceCode {
        InputSourceCode::Gamepad
    }

    fn new_run(&mut self) {}

    fn command(&mut self, _state: &SimState) -> Controls {
        self.poll();
        self.mapping.controls(&self.axes)
    }

    fn reset_request(&mut self) -> bool {
        std::mem::take(&mut self.reset_pressed)
    }

    fn start_request(&mut self) -> bool {
        self.poll();
        std::mem::take(&mut self.start_pressed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G29: &str = include_str!("../../../config/input/g29.toml");
    const XBOX: &str = include_str!("../../../config/input/xbox.toml");

    #[test]
    fn the_g29_mapping_reads_wheel_and_pedals() {
        let m = Mapping::parse("g29.toml", G29).unwrap();
        let mut axes = HashMap::new();
        // At rest: centred wheel, pedals up.
        assert_eq!(
            m.controls(&axes),
            Controls {
                steer: 0.0,
                throttle: 0.0,
                brake: 0.0
            }
        );
        // Full left lock, gas floored, brake half down.
        axes.insert(m.steer.code, -1.0);
        axes.insert(m.throttle.code, -1.0);
        axes.insert(m.brake.code, 0.0);
        let c = m.controls(&axes);
        assert_eq!(c.steer, 1.0, "full left is +1");
        assert_eq!(c.throttle, 1.0);
        assert!((c.brake - 0.5).abs() < 0.05, "{}", c.brake);
        axes.insert(m.steer.code, 1.0);
        assert_eq!(m.controls(&axes).steer, -1.0);
        assert!(m.reset.is_some());
        assert!(
            m.start.is_some() && m.start != m.reset,
            "a start button of its own"
        );
    }

    #[test]
    fn a_start_button_that_is_not_a_button_or_is_the_reset_is_refused() {
        let bad = G29.replace("start_button = \"BTN_START\"", "start_button = \"ABS_X\"");
        let e = Mapping::parse("g29.toml", &bad).unwrap_err().to_string();
        assert!(e.contains("start_button \"ABS_X\""), "{e}");
        let same = G29.replace(
            "start_button = \"BTN_START\"",
            "start_button = \"BTN_SELECT\"",
        );
        let e = Mapping::parse("g29.toml", &same).unwrap_err().to_string();
        assert!(e.contains("the same button"), "{e}");
    }

    #[test]
    fn dead_zones_and_clamping() {
        let m = Mapping::parse("xbox.toml", XBOX).unwrap();
        let mut axes = HashMap::new();
        axes.insert(m.steer.code, 0.05);
        axes.insert(m.throttle.code, -0.99);
        axes.insert(m.brake.code, 7.0);
        let c = m.controls(&axes);
        assert_eq!(c.steer, 0.0, "inside the steering dead zone");
        assert_eq!(c.throttle, 0.0, "a trigger at rest");
        assert_eq!(c.brake, 1.0, "out-of-range values clamp");
        axes.insert(m.steer.code, 0.55);
        let s = m.controls(&axes).steer;
        assert!(s < 0.0 && s > -0.55, "{s}");
    }

    #[test]
    fn bad_mappings_name_the_problem() {
        let e = Mapping::parse("m.toml", &G29.replace("ABS_Z", "ABS_Q")).unwrap_err();
        assert!(format!("{e:#}").contains("ABS_Q"), "{e:#}");
        let e = Mapping::parse("m.toml", "[steer]\naxis = \"ABS_X\"\n").unwrap_err();
        assert!(format!("{e:#}").contains("m.toml"), "{e:#}");
        let e = Mapping::parse("m.toml", &G29.replace("deadzone = 0.02", "deadzone = 0.9"))
            .unwrap_err();
        assert!(format!("{e:#}").contains("deadzone"), "{e:#}");
    }
}
