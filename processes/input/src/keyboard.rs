//! The keyboard, for trying the set without a wheel. Terminals report key presses (and their
//! auto-repeat), not releases, so the keys step the channels instead of holding them:
//!
//! | key | effect |
//! | --- | --- |
//! | Left / Right | steer 0.1 of full lock further that way; the wheel returns to centre by itself |
//! | Up | throttle +0.25 (and brake off) |
//! | Down | brake +0.25 (and throttle off) |
//! | Space | both pedals off |
//! | r | ask to be put back at the start (practice) |
//! | q, Esc | end the session: a normal stop (the supervisor is told on the input's stdout, stops the set, the file is finalised, exit 0) |
//! | Ctrl-C | interrupt, as Ctrl-C anywhere (SIGINT to the supervisor, exit 130) |
//!
//! The input process reads `/dev/tty` in raw mode with output processing left on (so the
//! supervisor's lines, printed to the same terminal, still start at the left edge); the
//! supervisor keeps it in the terminal's foreground process group, switches to the real-time
//! clock for it, and shows the keys and a status line.

use anyhow::{Context, Result};
use core::time::Duration;
use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use zcoach_core::control::Controls;
use zcoach_schemas::SimState;
use zcoach_schemas::codes::InputSourceCode;

const STEER_STEP: f64 = 0.1;
/// Steering returns toward the centre by this much per tick (full lock in 2.5 s).
const STEER_RETURN: f64 = 0.02;
const PEDAL_STEP: f64 = 0.25;

/// What a key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Left,
    Right,
    Up,
    Down,
    Release,
    Reset,
    /// q or Esc: the driver ends the session.
    Quit,
    /// Ctrl-C (raw mode turns it into a key).
    Interrupt,
}

/// The keys' effect on the command: pure, one press at a time, one tick at a time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KeyState {
    steer: f64,
    throttle: f64,
    brake: f64,
    reset: bool,
    quit: Option<Key>,
}

impl KeyState {
    pub fn press(&mut self, key: Key) {
        match key {
            Key::Left => self.steer = (self.steer + STEER_STEP).min(1.0),
            Key::Right => self.steer = (self.steer - STEER_STEP).max(-1.0),
            Key::Up => {
                self.throttle = (self.throttle + PEDAL_STEP).min(1.0);
                self.brake = 0.0;
            }
            Key::Down => {
                self.brake = (self.brake + PEDAL_STEP).min(1.0);
                self.throttle = 0.0;
            }
            Key::Release => {
                self.throttle = 0.0;
                self.brake = 0.0;
            }
            Key::Reset => self.reset = true,
            Key::Quit | Key::Interrupt => self.quit = self.quit.or(Some(key)),
        }
    }

    /// The command for this tick; then the wheel moves back toward the centre.
    pub fn tick(&mut self) -> Controls {
        let c = Controls {
            steer: self.steer,
            throttle: self.throttle,
            brake: self.brake,
        };
        self.steer -= self.steer.signum() * STEER_RETURN.min(self.steer.abs());
        c
    }

    pub fn take_reset(&mut self) -> bool {
        std::mem::take(&mut self.reset)
    }

    /// How the driver asked to end, if they did (the first request counts).
    pub fn quit(&self) -> Option<Key> {
        self.quit
    }
}

/// A terminal key as a [`Key`].
pub fn key_of(ev: &KeyEvent) -> Option<Key> {
    if ev.kind == KeyEventKind::Release {
        return None;
    }
    Some(match ev.code {
        KeyCode::Left => Key::Left,
        KeyCode::Right => Key::Right,
        KeyCode::Up => Key::Up,
        KeyCode::Down => Key::Down,
        KeyCode::Char(' ') => Key::Release,
        KeyCode::Char('r') | KeyCode::Char('R') => Key::Reset,
        KeyCode::Char('c') if ev.modifiers.contains(KeyModifiers::CONTROL) => Key::Interrupt,
        KeyCode::Char('q') | KeyCode::Esc => Key::Quit,
        _ => return None,
    })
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
}

impl Keyboard {
    pub fn open() -> Result<Self> {
        crossterm::terminal::enable_raw_mode()
            .context("keyboard input needs a terminal (/dev/tty) to read from")?;
        keep_output_processing();
        zcoach_runtime::elog!("keyboard: {}", zcoach_runtime::args::KEYBOARD_KEYS);
        Ok(Self {
            state: KeyState::default(),
            quit_sent: false,
        })
    }

    fn poll(&mut self) {
        while event::poll(Duration::ZERO).unwrap_or(false) {
            if let Ok(Event::Key(k)) = event::read()
                && let Some(key) = key_of(&k)
            {
                self.state.press(key);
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
        self.state = KeyState::default();
    }

    fn command(&mut self, _state: &SimState) -> Controls {
        self.poll();
        self.state.tick()
    }

    fn reset_request(&mut self) -> bool {
        self.state.take_reset()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_step_the_channels_and_the_wheel_recentres() {
        let mut k = KeyState::default();
        k.press(Key::Up);
        k.press(Key::Up);
        k.press(Key::Left);
        let c = k.tick();
        assert_eq!((c.throttle, c.brake), (0.5, 0.0));
        assert!((c.steer - 0.1).abs() < 1e-12, "left is positive");
        // Five ticks later the wheel is back in the centre, the throttle held.
        let c = (0..5).map(|_| k.tick()).last().unwrap();
        assert!(c.steer.abs() < 1e-12, "{}", c.steer);
        assert_eq!(c.throttle, 0.5);
        k.press(Key::Down);
        let c = k.tick();
        assert_eq!((c.throttle, c.brake), (0.0, 0.25));
        for _ in 0..20 {
            k.press(Key::Right);
        }
        assert_eq!(k.tick().steer, -1.0, "clamped at full lock");
        k.press(Key::Release);
        assert_eq!(k.tick().brake, 0.0);
        k.press(Key::Reset);
        assert!(k.take_reset());
        assert!(!k.take_reset(), "a reset request is taken once");
    }

    #[test]
    fn terminal_keys_map_and_releases_are_ignored() {
        let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(key_of(&ctrl_c), Some(Key::Interrupt));
        let q = KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE);
        assert_eq!(key_of(&q), Some(Key::Quit));
        let mut k = KeyState::default();
        k.press(Key::Quit);
        k.press(Key::Interrupt);
        assert_eq!(k.quit(), Some(Key::Quit), "the first request counts");
        assert_eq!(
            key_of(&KeyEvent::new(KeyCode::Char('c'), KeyModifiers::NONE)),
            None
        );
        let mut up = KeyEvent::new(KeyCode::Up, KeyModifiers::NONE);
        assert_eq!(key_of(&up), Some(Key::Up));
        up.kind = KeyEventKind::Release;
        assert_eq!(key_of(&up), None);
    }
}
