//! The keyboard as Shadertoy's keyboard texture numbers it: winit's physical keys as
//! JavaScript key codes (the window-free input code takes the codes).

use winit::keyboard::KeyCode;

/// The JavaScript key code of a physical key (the codes Shadertoy's keyboard texture
/// uses: 65–90 letters, 48–57 digits, 37–40 arrows, 32 space, …); None for keys without one.
pub fn js_key_code(key: KeyCode) -> Option<u8> {
    use KeyCode::*;
    let letters = [
        KeyA, KeyB, KeyC, KeyD, KeyE, KeyF, KeyG, KeyH, KeyI, KeyJ, KeyK, KeyL, KeyM, KeyN, KeyO, KeyP, KeyQ, KeyR,
        KeyS, KeyT, KeyU, KeyV, KeyW, KeyX, KeyY, KeyZ,
    ];
    if let Some(i) = letters.iter().position(|&k| k == key) {
        return Some(65 + i as u8);
    }
    let digits = [
        Digit0, Digit1, Digit2, Digit3, Digit4, Digit5, Digit6, Digit7, Digit8, Digit9,
    ];
    if let Some(i) = digits.iter().position(|&k| k == key) {
        return Some(48 + i as u8);
    }
    let numpad = [
        Numpad0, Numpad1, Numpad2, Numpad3, Numpad4, Numpad5, Numpad6, Numpad7, Numpad8, Numpad9,
    ];
    if let Some(i) = numpad.iter().position(|&k| k == key) {
        return Some(96 + i as u8);
    }
    let f = [F1, F2, F3, F4, F5, F6, F7, F8, F9, F10, F11, F12];
    if let Some(i) = f.iter().position(|&k| k == key) {
        return Some(112 + i as u8);
    }
    Some(match key {
        Backspace => 8,
        Tab => 9,
        Enter | NumpadEnter => 13,
        ShiftLeft | ShiftRight => 16,
        ControlLeft | ControlRight => 17,
        AltLeft | AltRight => 18,
        Pause => 19,
        CapsLock => 20,
        Escape => 27,
        Space => 32,
        PageUp => 33,
        PageDown => 34,
        End => 35,
        Home => 36,
        ArrowLeft => 37,
        ArrowUp => 38,
        ArrowRight => 39,
        ArrowDown => 40,
        Insert => 45,
        Delete => 46,
        NumpadMultiply => 106,
        NumpadAdd => 107,
        NumpadSubtract => 109,
        NumpadDecimal => 110,
        NumpadDivide => 111,
        Semicolon => 186,
        Equal => 187,
        Comma => 188,
        Minus => 189,
        Period => 190,
        Slash => 191,
        Backquote => 192,
        BracketLeft => 219,
        Backslash => 220,
        BracketRight => 221,
        Quote => 222,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_have_their_javascript_codes() {
        assert_eq!(js_key_code(KeyCode::KeyA), Some(65));
        assert_eq!(js_key_code(KeyCode::ArrowUp), Some(38));
        assert_eq!(js_key_code(KeyCode::Space), Some(32));
        assert_eq!(js_key_code(KeyCode::Digit7), Some(55));
        assert_eq!(js_key_code(KeyCode::F12), Some(123));
    }
}
