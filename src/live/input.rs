//! The window's input as a shader sees it, as in Shadertoy: the mouse (`iMouse`), and
//! the keyboard: for each key (by JavaScript key code), whether it is down, whether it
//! went down since the previous frame, and a toggle that flips at each press. Headless
//! runs have the mouse at zero and every key up.

use glam::{Vec2, Vec4};

/// Shadertoy's iMouse.
#[derive(Clone, Copy, Debug, Default)]
pub struct MouseState {
    pos: Vec2,
    held_pos: Vec2,
    click: Vec2,
    down: bool,
    pub clicked_this_frame: bool,
    ever: bool,
}

impl MouseState {
    /// xy: the position while a button is held; zw: the click, z > 0 while held,
    /// w > 0 on the frame of the click.
    pub fn uniform(&self) -> Vec4 {
        if !self.ever {
            return Vec4::ZERO;
        }
        let z = if self.down { self.click.x } else { -self.click.x };
        let w = if self.clicked_this_frame {
            self.click.y
        } else {
            -self.click.y
        };
        Vec4::new(self.held_pos.x, self.held_pos.y, z, w)
    }

    pub fn moved(&mut self, p: Vec2) {
        self.pos = p;
        if self.down {
            self.held_pos = p;
        }
    }

    pub fn button(&mut self, down: bool) {
        self.down = down;
        if down {
            self.ever = true;
            self.click = self.pos;
            self.held_pos = self.pos;
            self.clicked_this_frame = true;
        }
    }
}

/// Three 256-bit rows: down, pressed this frame, toggled (`globals._keys`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Keyboard {
    bits: [u32; 24],
}

impl Keyboard {
    fn set(&mut self, row: usize, code: u8, on: bool) {
        let (word, bit) = (row * 8 + code as usize / 32, code as u32 % 32);
        if on {
            self.bits[word] |= 1 << bit;
        } else {
            self.bits[word] &= !(1 << bit);
        }
    }

    fn get(&self, row: usize, code: u8) -> bool {
        self.bits[row * 8 + code as usize / 32] >> (code as u32 % 32) & 1 == 1
    }

    /// Key `code` went down (a repeat of a held key is not a press) or up.
    pub fn key(&mut self, code: u8, down: bool) {
        let was = self.get(0, code);
        if down && !was {
            self.set(1, code, true);
            let t = self.get(2, code);
            self.set(2, code, !t);
        }
        self.set(0, code, down);
    }

    /// A frame was drawn: what was pressed is no longer "pressed this frame".
    pub fn frame_done(&mut self) {
        self.bits[8..16].fill(0);
    }

    /// Every key up (the window lost the focus: keys released elsewhere never come back).
    pub fn release_all(&mut self) {
        self.bits[..8].fill(0);
    }

    /// The uniform's words.
    pub fn bits(&self) -> [u32; 24] {
        self.bits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mouse_follows_shadertoy() {
        let mut m = MouseState::default();
        assert_eq!(m.uniform(), Vec4::ZERO);
        m.moved(Vec2::new(10.0, 20.0));
        m.button(true);
        assert_eq!(m.uniform(), Vec4::new(10.0, 20.0, 10.0, 20.0));
        m.clicked_this_frame = false;
        m.moved(Vec2::new(15.0, 25.0));
        assert_eq!(m.uniform(), Vec4::new(15.0, 25.0, 10.0, -20.0));
        m.button(false);
        assert_eq!(m.uniform(), Vec4::new(15.0, 25.0, -10.0, -20.0));
    }

    #[test]
    fn down_pressed_and_toggled_as_shadertoy() {
        let mut k = Keyboard::default();
        // A's JavaScript key code
        let a = 65;
        k.key(a, true);
        assert!(k.get(0, a) && k.get(1, a) && k.get(2, a));
        k.frame_done();
        assert!(k.get(0, a) && !k.get(1, a) && k.get(2, a));
        // a held key's repeats are not presses
        k.key(a, true);
        assert!(!k.get(1, a) && k.get(2, a));
        k.key(a, false);
        assert!(!k.get(0, a) && k.get(2, a));
        k.key(a, true);
        assert!(k.get(1, a) && !k.get(2, a), "the second press toggles back");
        // the bits are where the prelude reads them: row * 8 words + code / 32
        let mut only = Keyboard::default();
        only.key(39, true);
        assert_eq!(only.bits()[1], 1 << 7);
        assert_eq!(only.bits()[8 + 1], 1 << 7);
        assert_eq!(only.bits()[16 + 1], 1 << 7);
    }
}
