//! `eprintln!`, `eprint!`, `println!` and `print!` that never panic. std's panic when
//! the write fails, and a closed stderr or stdout (`2>&1 | head -1`, a log collector
//! that died) must lose the message, never the work. The first module of src/lib.rs
//! and of src/main.rs, with `#[macro_use]`, so that every module's calls are these
//! (each crate uses some of them).
#![allow(unused_macros)]

macro_rules! eprintln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

macro_rules! eprint {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($t)*);
    }};
}

macro_rules! println {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

macro_rules! print {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}
