//! The keyboard, for driving the set without a wheel. Where the terminal reports key
//! releases (the kitty keyboard protocol, see `kitty`), keys are held: a held arrow turns the
//! wheel, which returns to the centre when let go, and a held Up or Down presses its pedal;
//! elsewhere each press steps (core's `drivers::keys` has the rates and steps):
//!
//! | key | effect |
//! | --- | --- |
//! | Left / Right | hold: turn the wheel that way (let go: it returns to the centre); step: 2.8 degrees a press |
//! | Up | hold: throttle; step: a quarter more throttle (and brake off) |
//! | Down | hold: brake; step: a quarter more brake (and throttle off) |
//! | Space | both pedals off |
//! | r | ask to be put back at the start (practice) |
//! | Enter | ready: start the trial waiting at its gate |
//! | q, Esc | end the session: a normal stop (the supervisor is told on the input's stdout, stops the set, the file is finalised, exit 0) |
//! | Ctrl-C | interrupt, as Ctrl-C anywhere (SIGINT to the supervisor, exit 130) |
//!
//! The input process reads `/dev/tty` in raw mode with output processing left on (so the
//! supervisor's lines, printed to the same terminal, still start at the left edge); the
//! supervisor keeps it in the terminal's foreground process group, switches to the real-time
//! clock for it, and shows the keys, how they work in this terminal, and a status line.

use anyhow::{Context, Result};
use core::time::Duration;
use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use zcoach_core::control::Controls;
use zcoach_core::drivers::keys::{DriveKey, KeyMode, Keys};
use zcoach_schemas::SimState;
use zcoach_schemas::codes::InputSourceCode;

/// What a terminal key means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Drive(DriveKey),
    /// Space: both pedals off.
    Release,
    Reset,
    /// Enter: the driver is ready (a trial's gate opens).
    Start,
    /// q or Esc: the driver ends the session.
    Quit,
    /// Ctrl-C (raw mode turns it into a key).
    Interrupt,
}

/// A key going down or coming up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Down(Key),
    Up(DriveKey),
}

/// The keys' effect on the command, one stroke at a time, one tick at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyState {
    keys: Keys,
    reset: bool,
    start: bool,
    quit: Option<Key>,
}

impl KeyState {
    pub fn new(mode: KeyMode) -> Self {
        Self {
            keys: Keys::new(mode),
            reset: false,
            start: false,
            quit: None,
        }
    }

    pub fn stroke(&mut self, stroke: Stroke) {
        match stroke {
            Stroke::Up(k) => self.keys.release(k),
            Stroke::Down(Key::Drive(k)) => self.keys.press(k),
            Stroke::Down(Key::Release) => self.keys.release_pedals(),
            Stroke::Down(Key::Reset) => self.reset = true,
            Stroke::Down(Key::Start) => self.start = true,
            Stroke::Down(key @ (Key::Quit | Key::Interrupt)) => self.quit = self.quit.or(Some(key)),
        }
    }

    /// The command for a period of `dt` seconds, the car at `speed` (m/s).
    pub fn tick(&mut self, dt: f64, speed: f64) -> Controls {
        self.keys.tick(dt, speed)
    }

    /// A new run: the wheel centred, the pedals up, the keys let go.
    pub fn new_run(&mut self) {
        self.keys.clear();
    }

    pub fn take_reset(&mut self) -> bool {
        std::mem::take(&mut self.reset)
    }

    pub fn take_start(&mut self) -> bool {
        std::mem::take(&mut self.start)
    }

    /// How the driver asked to end, if they did (the first request counts).
    pub fn quit(&self) -> Option<Key> {
        self.quit
    }
}

/// A terminal key event as a stroke: releases of the driving keys count, others are dropped.
pub fn stroke_of(ev: &KeyEvent) -> Option<Stroke> {
    let drive = match ev.code {
        KeyCode::Left => Some(DriveKey::Left),
        KeyCode::Right => Some(DriveKey::Right),
        KeyCode::Up => Some(DriveKey::Up),
        KeyCode::Down => Some(DriveKey::Down),
        _ => None,
    };
    if ev.kind == KeyEventKind::Release {
        return drive.map(Stroke::Up);
    }
    if let Some(k) = drive {
        return Some(Stroke::Down(Key::Drive(k)));
    }
    Some(Stroke::Down(match ev.code {
        KeyCode::Char(' ') => Key::Release,
        KeyCode::Char('r') | KeyCode::Char('R') => Key::Reset,
        KeyCode::Enter => Key::Start,
        KeyCode::Char('c') if ev.modifiers.contains(KeyModifiers::CONTROL) => Key::Interrupt,
        KeyCode::Char('q') | KeyCode::Esc => Key::Quit,
        _ => return None,
    }))
}

/// What the driver is told about the keys in this terminal.
pub fn mode_words(mode: KeyMode) -> &'static str {
    match mode {
        KeyMode::Hold => {
            "this terminal reports key releases: hold the arrows to steer and drive, let go \
             and the wheel returns to the centre"
        }
        KeyMode::Step => {
            "this terminal reports key presses only (kitty, foot, WezTerm, Ghostty and recent \
             Alacritty report releases): each press turns the wheel 2.8 degrees or adds a \
             quarter of a pedal, the wheel drifts back by itself, space lets the pedals go"
        }
    }
}

/// Raw mode switches output processing off, so a line feed stops moving to the left edge and
/// every line the supervisor prints starts where the last one ended; it is switched back on.
fn keep_output_processing() {
    use nix::sys::termios::{OutputFlags, SetArg, tcgetattr, tcsetattr};
    let Ok(tty) = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open("/dev/tty")
    else {
        return;
    };
    if let Ok(mut t) = tcgetattr(&tty) {
        t.output_flags |= OutputFlags::OPOST | OutputFlags::ONLCR;
        let _ = tcsetattr(&tty, SetArg::TCSANOW, &t);
    }
}

/// The terminal in raw mode, restored when dropped.
pub struct Keyboard {
    state: KeyState,
    quit_sent: bool,
    period: f64,
    /// Key releases switched on in the terminal (hold mode), undone when dropped.
    _releases: Option<super::kitty::Releases>,
}

impl Keyboard {
    /// The terminal in raw mode, asked for key releases; `period` is the control period (s).
    pub fn open(period: f64) -> Result<Self> {
        crossterm::terminal::enable_raw_mode()
            .context("keyboard input needs a terminal (/dev/tty) to read from")?;
        keep_output_processing();
        let releases = super::kitty::enable();
        let mode = if releases.is_some() {
            KeyMode::Hold
        } else {
            KeyMode::Step
        };
        zcoach_runtime::elog!("keyboard: {}", zcoach_runtime::args::KEYBOARD_KEYS);
        // To the terminal, through the supervisor (this process's stderr is its log).
        zcoach_runtime::ready::announce_words(&format!("keyboard: {}", mode_words(mode)));
        Ok(Self {
            state: KeyState::new(mode),
            quit_sent: false,
            period,
            _releases: releases,
        })
    }

    fn poll(&mut self) {
        while event::poll(Duration::ZERO).unwrap_or(false) {
            if let Ok(Event::Key(k)) = event::read()
                && let Some(stroke) = stroke_of(&k)
            {
                self.state.stroke(stroke);
            }
        }
        if let Some(key) = self.state.quit().filter(|_| !self.quit_sent) {
            // q asks the supervisor for a normal stop (a line on stdout); Ctrl-C (a key in raw
            // mode) is handed on as the signal it would have been.
            if key == Key::Interrupt {
                let _ = nix::sys::signal::kill(
                    nix::unistd::getppid(),
                    nix::sys::signal::Signal::SIGINT,
                );
            } else {
                zcoach_runtime::ready::announce_driver_end();
            }
            self.quit_sent = true;
        }
    }
}

impl Drop for Keyboard {
    fn drop(&mut self) {
        let _ = crossterm::terminal::disable_raw_mode();
    }
}

impl super::sources::Source for Keyboard {
    fn code(&self) -> InputSourceCode {
        InputSourceCode::Keyboard
    }

    fn new_run(&mut self) {
        self.state.new_run();
    }

    fn command(&mut self, state: &SimState) -> Controls {
        self.poll();
        self.state.tick(self.period, state.speed)
    }

    fn reset_request(&mut self) -> bool {
        self.state.take_reset()
    }

    fn start_request(&mut self) -> bool {
        self.poll();
        self.state.take_start()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, kind: KeyEventKind) -> KeyEvent {
        let mut k = KeyEvent::new(code, KeyModifiers::NONE);
        k.kind = kind;
        k
    }

    #[test]
    fn held_keys_drive_and_releases_let_go() {
        let mut k = KeyState::new(KeyMode::Hold);
        for ev in [
            key(KeyCode::Left, KeyEventKind::Press),
            key(KeyCode::Left, KeyEventKind::Repeat),
            key(KeyCode::Up, KeyEventKind::Press),
        ] {
            k.stroke(stroke_of(&ev).unwrap());
        }
        let c = k.tick(0.2, 0.0);
        assert!(c.steer > 0.0 && c.throttle > 0.0, "{c:?}");
        k.stroke(stroke_of(&key(KeyCode::Left, KeyEventKind::Release)).unwrap());
        k.stroke(stroke_of(&key(KeyCode::Up, KeyEventKind::Release)).unwrap());
        let c = k.tick(0.5, 0.0);
        assert_eq!((c.steer, c.throttle), (0.0, 0.0), "let go: back to rest");
        k.stroke(Stroke::Down(Key::Reset));
        assert!(k.take_reset());
        assert!(!k.take_reset(), "a reset request is taken once");
        let enter = KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE);
        k.stroke(stroke_of(&enter).unwrap());
        assert!(k.take_start() && !k.take_start(), "Enter starts, once");
    }

    #[test]
    fn terminal_keys_map_and_only_driving_keys_release() {
        let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(stroke_of(&ctrl_c), Some(Stroke::Down(Key::Interrupt)));
        let q = KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE);
        assert_eq!(stroke_of(&q), Some(Stroke::Down(Key::Quit)));
        let mut k = KeyState::new(KeyMode::Step);
        k.stroke(Stroke::Down(Key::Quit));
        k.stroke(Stroke::Down(Key::Interrupt));
        assert_eq!(k.quit(), Some(Key::Quit), "the first request counts");
        assert_eq!(
            stroke_of(&KeyEvent::new(KeyCode::Char('c'), KeyModifiers::NONE)),
            None
        );
        assert_eq!(
            stroke_of(&key(KeyCode::Up, KeyEventKind::Release)),
            Some(Stroke::Up(DriveKey::Up))
        );
        assert_eq!(
            stroke_of(&key(KeyCode::Char('q'), KeyEventKind::Release)),
            None
        );
    }
}
